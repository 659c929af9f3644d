// Entry of the `mocapz view` page: reads the inlined data, runs forward kinematics on every
// frame, draws decoded (and original) skeletons, wires the controls and window.mocapzViewer.
import { Kinematics } from './fk.js';
import { View } from './scene.js';
import {
  NEUTRAL_JOINT, ORIGINAL_JOINT, DECODED_BONE, ORIGINAL_BONE, errorColor, legendGradient, css,
} from './colors.js';

const $ = (id) => document.getElementById(id);

function readData() {
  const data = JSON.parse($('mocapz-data').textContent);
  if (data.mocapz_view !== 1) throw new Error(`unsupported view data version ${data.mocapz_view}`);
  const values = data.frames * data.channels_per_frame;
  if (!(data.frames >= 1)) throw new Error('the motion has no frames');
  if (data.decoded.length !== values) throw new Error(`decoded has ${data.decoded.length} values, expected ${values}`);
  if (data.original && data.original.length !== values) throw new Error(`original has ${data.original.length} values, expected ${values}`);
  return data;
}

// Bounds over all frames: box, lowest y, widest x extent and largest diagonal of one pose.
function bounds(pos, points, frames) {
  const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
  let width = 0, size = 0;
  for (let f = 0; f < frames; ++f) {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let p = 0; p < points; ++p)
      for (let q = 0; q < 3; ++q) {
        const v = pos[(f * points + p) * 3 + q];
        lo[q] = Math.min(lo[q], v);
        hi[q] = Math.max(hi[q], v);
      }
    width = Math.max(width, hi[0] - lo[0]);
    size = Math.max(size, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
    for (let q = 0; q < 3; ++q) { min[q] = Math.min(min[q], lo[q]); max[q] = Math.max(max[q], hi[q]); }
  }
  return { min, max, width, size };
}

// Per point: |a - b|, cm.
function distances(a, b) {
  const out = new Float64Array(a.length / 3);
  for (let i = 0; i < out.length; ++i) out[i] = Math.hypot(a[i * 3] - b[i * 3], a[i * 3 + 1] - b[i * 3 + 1], a[i * 3 + 2] - b[i * 3 + 2]);
  return out;
}

function union(a, b, dx) {
  return {
    min: a.min.map((v, q) => Math.min(v, b.min[q] + (q === 0 ? dx : 0))),
    max: a.max.map((v, q) => Math.max(v, b.max[q] + (q === 0 ? dx : 0))),
  };
}

function start() {
  const data = readData();
  const { frames, fps, skeleton } = data;
  const tolerance = data.tolerance_cm;
  const fk = new Kinematics(skeleton);
  const points = fk.pointCount;
  const decoded = fk.allFrames(data.decoded, frames, data.channels_per_frame);
  const original = data.original ? fk.allFrames(data.original, frames, data.channels_per_frame) : null;
  const errors = original && distances(decoded, original);

  const db = bounds(decoded, points, frames);
  const ob = original && bounds(original, points, frames);
  const radius = Math.max(db.size * 0.013, 0.3);
  // Beside: far enough apart along x that the two never touch, whatever the pose.
  const besideDx = original ? Math.max(db.width, ob.width) + Math.max(db.size * 0.3, radius * 6) : 0;
  const box = original ? union(db, ob, besideDx) : db;
  const view = new View($('view'), { box, floorY: Math.min(db.min[1], ob ? ob.min[1] : Infinity), radius });

  const parents = skeleton.points.map((p) => p.parent);
  const decodedFigure = view.addFigure(parents, radius, NEUTRAL_JOINT, DECODED_BONE);
  const originalFigure = original && view.addFigure(parents, radius, ORIGINAL_JOINT, ORIGINAL_BONE);

  const colorsAt = (f) => original
    ? Array.from(errors.subarray(f * points, (f + 1) * points), (e) => errorColor(e, tolerance))
    : parents.map(() => NEUTRAL_JOINT.slice());

  let current = 0, mode = 'beside', playing = false, speed = 1, clock = 0, last = 0;

  function show(f) {
    current = f;
    decodedFigure.update(decoded, f * points * 3, 0);
    if (original) {
      decodedFigure.setJointColors(colorsAt(f));
      originalFigure.update(original, f * points * 3, mode === 'beside' ? besideDx : 0);
      let worst = 0;
      for (let p = 1; p < points; ++p) if (errors[f * points + p] > errors[f * points + worst]) worst = p;
      $('frame-error').textContent = `this frame: max ${errors[f * points + worst].toFixed(3)} cm (${skeleton.points[worst].name})`;
    }
    $('timeline').value = String(f);
    $('counter').textContent = `frame ${f} / ${frames - 1} · ${(f / fps).toFixed(3)} s`;
    view.render();
  }

  function setFrame(i) {
    const f = Math.min(Math.max(Math.round(Number(i)) || 0, 0), frames - 1);
    clock = f;
    show(f);
  }

  function tick(now) {
    if (!playing) return;
    // A frame's timestamp may precede the play() call that requested it.
    clock = (clock + Math.max(now - last, 0) / 1000 * fps * speed) % frames;
    last = now;
    if (Math.floor(clock) !== current) show(Math.floor(clock));
    requestAnimationFrame(tick);
  }

  function play() {
    if (playing) return;
    playing = true;
    last = performance.now();
    $('play').textContent = 'Pause';
    requestAnimationFrame(tick);
  }

  function pause() {
    playing = false;
    $('play').textContent = 'Play';
  }

  function setSpeed(x) {
    const s = Number(x);
    if (!(s > 0 && Number.isFinite(s))) throw new Error(`speed must be a positive number, got ${x}`);
    speed = s;
    const select = $('speed');
    if (![...select.options].some((o) => Number(o.value) === s)) select.add(new Option(`${s}×`, String(s)));
    select.value = [...select.options].find((o) => Number(o.value) === s).value;
  }

  function setMode(m) {
    if (!original) return;
    if (m !== 'beside' && m !== 'over') throw new Error(`mode must be "beside" or "over", got ${m}`);
    mode = m;
    originalFigure.setGhost(m === 'over');
    $('mode').textContent = `original: ${m}`;
    show(current);
  }

  document.title = `mocapz view — ${data.name}`;
  $('title').textContent = `${data.name} · ${frames} frames at ${fps} fps`;
  if (original) {
    $('figures').innerHTML = '<span class="swatch" id="sw-d"></span> decoded &nbsp;<span class="swatch" id="sw-o"></span> original';
    $('sw-d').style.background = css(errorColor(0, 1));
    $('sw-o').style.background = css(ORIGINAL_JOINT);
    $('figures').append(data.original_name ? ` (${data.original_name})` : '');
    $('legend-bar').style.background = legendGradient();
    $('legend-max').textContent = `≥ ${tolerance} cm`;
    $('legend').hidden = false;
    $('mode').hidden = false;
    $('mode').addEventListener('click', () => setMode(mode === 'beside' ? 'over' : 'beside'));
  } else {
    $('note').hidden = false;
  }
  $('timeline').max = String(frames - 1);
  $('timeline').addEventListener('input', (e) => { pause(); setFrame(e.target.value); });
  $('play').addEventListener('click', () => (playing ? pause() : play()));
  $('speed').addEventListener('change', (e) => setSpeed(e.target.value));
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
    if (e.key === ' ') { e.preventDefault(); playing ? pause() : play(); }
    if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') { pause(); setFrame(current + (e.key === 'ArrowRight' ? 1 : -1)); }
  });
  setFrame(0);

  const slice = (arr, f) => Array.from(arr.subarray(f * points * 3, (f + 1) * points * 3));
  const checkFrame = (f) => {
    if (!(Number.isInteger(f) && f >= 0 && f < frames)) throw new Error(`frame ${f} out of range 0..${frames - 1}`);
    return f;
  };
  return {
    frames, setFrame, frame: () => current, play, pause, setSpeed, setMode, mode: () => mode,
    positions(which, f) {
      const arr = which === 'decoded' ? decoded : which === 'original' ? original : undefined;
      if (arr === undefined) throw new Error(`positions: "decoded" or "original", got ${which}`);
      return arr && slice(arr, checkFrame(f));
    },
    errors: (f) => errors && Array.from(errors.subarray(checkFrame(f) * points, (f + 1) * points)),
    // Decoded joints' sRGB bytes at frame f, for the screenshot check.
    colors: (f) => colorsAt(checkFrame(f)),
  };
}

function run() {
  try {
    const api = start();
    api.ready = new Promise((resolve) => requestAnimationFrame(() => resolve(true)));
    window.mocapzViewer = api;
  } catch (e) {
    $('error').hidden = false;
    $('error').textContent = `mocapz view: ${e.message}`;
    throw e;
  }
}

run();
