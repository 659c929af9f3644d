// Forward kinematics of the view data, in Float64: the same operations in the same order as
// src/mocap/fk.cpp, so positions agree with `mocapz extract` to well under 1e-3 cm.

const AXIS = { x: 0, y: 1, z: 2 };

function parseDof(c) {
  if (c === 'l') return { kind: 'l', axis: -1 };
  const kind = c[0], axis = AXIS[c[1]];
  if (c.length !== 2 || (kind !== 't' && kind !== 'r') || axis === undefined) throw new Error(`unknown channel "${c}"`);
  return { kind, axis };
}

// out = a * b, 3x3 row-major; out may not alias a or b.
function mul3(a, b, out) {
  for (let r = 0; r < 3; ++r)
    for (let c = 0; c < 3; ++c) out[r * 3 + c] = a[r * 3] * b[c] + a[r * 3 + 1] * b[3 + c] + a[r * 3 + 2] * b[6 + c];
}

// out[o..o+2] = base + m * v (m at offset mo in its array).
function addMulVec(base, bo, m, mo, v, out, o) {
  const x = v[0], y = v[1], z = v[2];
  out[o] = base[bo] + (m[mo] * x + m[mo + 1] * y + m[mo + 2] * z);
  out[o + 1] = base[bo + 1] + (m[mo + 3] * x + m[mo + 4] * y + m[mo + 5] * z);
  out[o + 2] = base[bo + 2] + (m[mo + 6] * x + m[mo + 7] * y + m[mo + 8] * z);
}

// One bone's rotation R (row-major), translation t (cm) and length change from its channels.
function applyChannels(fixedAxes, dofs, values, vo, cmPerUnit, R, t) {
  R.fill(0);
  R[0] = R[4] = R[8] = 1;
  t.fill(0);
  let stretch = 0;
  for (let i = 0; i < dofs.length; ++i) {
    const { kind, axis: a } = dofs[i], v = values[vo + i];
    if (kind === 'l') { stretch = v; continue; }
    if (kind === 't') { t[a] += v * cmPerUnit; continue; }
    const j = (a + 1) % 3, k = (a + 2) % 3, r = v * Math.PI / 180, cs = Math.cos(r), sn = Math.sin(r);
    for (let q = 0; q < 3; ++q) {
      // Fixed axes: rows j, k of R (R = Ra * R); current axes: columns j, k (R = R * Ra).
      const ij = fixedAxes ? j * 3 + q : q * 3 + j, ik = fixedAxes ? k * 3 + q : q * 3 + k;
      const rj = R[ij], rk = R[ik];
      if (fixedAxes) { R[ij] = cs * rj - sn * rk; R[ik] = sn * rj + cs * rk; }
      else { R[ij] = cs * rj + sn * rk; R[ik] = -sn * rj + cs * rk; }
    }
  }
  return stretch;
}

export class Kinematics {
  constructor(skeleton) {
    this.asf = skeleton.format === 'asf';
    if (!this.asf && skeleton.format !== 'bvh') throw new Error(`unknown skeleton format "${skeleton.format}"`);
    this.cmPerUnit = skeleton.cm_per_unit;
    this.pointCount = skeleton.points.length;
    this.bones = skeleton.bones.map((b, k) => {
      if (b.parent >= k) throw new Error(`bone ${k} (${b.name}) comes before its parent`);
      return {
        parent: b.parent, firstValue: b.first_value, startPoint: b.start_point,
        dofs: b.dofs.map(parseDof), stretches: b.dofs.includes('l'),
        pre: Float64Array.from(b.pre), post: Float64Array.from(b.post),
        vector: Float64Array.from(b.vector_cm), base: Float64Array.from(b.base_cm),
        lengthDir: Float64Array.from(b.length_dir_cm),
      };
    });
    this.world = new Float64Array(this.bones.length * 9);
  }

  // Joint points of one frame (values[vo...]) into out[oo...], x y z per point, cm.
  pose(values, vo, out, oo) {
    const R = new Float64Array(9), t = new Float64Array(3), v = new Float64Array(3);
    const m1 = new Float64Array(9), m2 = new Float64Array(9), G = this.world;
    const identity = Float64Array.of(1, 0, 0, 0, 1, 0, 0, 0, 1), zero = new Float64Array(3);
    this.bones.forEach((b, k) => {
      const stretch = applyChannels(this.asf, b.dofs, values, vo + b.firstValue, this.cmPerUnit, R, t);
      const Gp = b.parent < 0 ? identity : G.subarray(b.parent * 9, b.parent * 9 + 9);
      const Pp = b.parent < 0 ? zero : out, po = b.parent < 0 ? 0 : oo + b.parent * 3;
      const Gk = G.subarray(k * 9, k * 9 + 9), pk = oo + k * 3;
      if (!this.asf) {
        mul3(Gp, R, Gk);
        for (let q = 0; q < 3; ++q) v[q] = b.base[q] + t[q];
        addMulVec(Pp, po, Gp, 0, v, out, pk);
        return;
      }
      mul3(Gp, b.pre, m1);
      mul3(m1, R, m2);
      mul3(m2, b.post, Gk);
      if (b.parent < 0) {
        for (let q = 0; q < 3; ++q) out[pk + q] = b.base[q] + t[q];
        return;
      }
      let start = Pp, so = po;
      if (b.startPoint >= 0) {
        addMulVec(zero, 0, b.pre, 0, t, v, 0);
        so = oo + b.startPoint * 3;
        addMulVec(Pp, po, Gp, 0, v, out, so);
        start = out;
      }
      for (let q = 0; q < 3; ++q) v[q] = b.stretches ? b.vector[q] + stretch * b.lengthDir[q] : b.vector[q];
      addMulVec(start, so, Gk, 0, v, out, pk);
    });
  }

  // Every frame's joint points, frame-major: frames * pointCount * 3 cm.
  allFrames(values, frames, channelsPerFrame) {
    const out = new Float64Array(frames * this.pointCount * 3);
    for (let f = 0; f < frames; ++f) this.pose(values, f * channelsPerFrame, out, f * this.pointCount * 3);
    return out;
  }
}
