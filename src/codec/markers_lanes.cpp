// MarkerLayout::channels_from_lane_markers: channels_from_markers (SolveRules::Portable) for
// kLanes frames at once, a frame per lane of a vector register (docs/PIPELINE.md, "The lane
// decoder"). Every step is the scalar code's arithmetic in the scalar code's order
// (mocap/lane_math.hpp, mocap/portable_trig.hpp), so each lane holds exactly the bits the
// scalar decoder computes for its frame; a lane meeting a case the lanes do not handle (a
// degenerate axis frame, a Newton step that fails, constant rotation channels, repeated
// axes) is handed to the scalar functions for that bone. The body is compiled three times, for
// SSE2, AVX2 and AVX-512 (flatten: everything it calls is inlined and compiled for that target).
#include <Eigen/Geometry>

#include "codec/basis_product.hpp"
#include "codec/markers.hpp"
#include "mocap/error.hpp"
#include "mocap/lane_eigen.hpp"
#include "mocap/portable_trig.hpp"
#include "mocap/refine_rotation.hpp"
#include "mocap/rotation.hpp"

namespace mocapz::codec {
namespace {

using lane_math::Mat3;
using lane_math::Quat;
using lane_math::Vec3;
using LV = Vec3<Lanes>;
using LM = Mat3<Lanes>;

using lane_math::broadcast;
using lane_math::lane_of;
using lane_math::set_lane;
using lane_math::lane_identity;
void scatter(double* const* frames, int channel, Lanes v) {
  for (int l = 0; l < kLanes; ++l) frames[l][channel] = v[l];
}

// axis_rotation (rotation.cpp) of every lane's angle.
LM axis_rotation_lanes(int axis, Lanes degrees) {
  Lanes s, c;
  portable::sincos_degrees(degrees, s, c);
  const Lanes o = 0.0, i = 1.0;
  switch (axis) {
    case 0: return {{{i, o, o}, {o, c, -s}, {o, s, c}}};
    case 1: return {{{c, o, s}, {o, i, o}, {-s, o, c}}};
    default: return {{{c, -s, o}, {s, c, o}, {o, o, i}}};
  }
}

// rotation.cpp's decompose_three: R = R_i(a)·R_j(b)·R_k(c), degrees.
void decompose_three_lanes(const LM& R, int i, int j, int k, Lanes out[3]) {
  const bool cyclic = (j == (i + 1) % 3);
  const double s = cyclic ? 1.0 : -1.0;
  const Lanes v = s * R(i, k);
  const Lanes sb = select(v < Lanes(-1.0), Lanes(-1.0), select(Lanes(1.0) < v, Lanes(1.0), v));  // std::clamp
  const Lanes b = portable::asin(sb);
  const LaneMask free = abs(sb) < Lanes(1.0 - 1e-12);
  Lanes a = portable::atan2(-s * R(j, k), R(k, k));
  Lanes c = portable::atan2(-s * R(i, j), R(i, i));
  if (any(!free)) {  // gimbal lock: only a±c is determined; put it all in a
    a = select(free, a, portable::atan2(s * R(k, j), R(j, j)));
    c = select(free, c, Lanes(0.0));
  }
  out[0] = a * kDegPerRad;
  out[1] = b * kDegPerRad;
  out[2] = c * kDegPerRad;
}

// rotation.cpp's project_to_two_axes: Newton on (a, b), degrees in and out; `ok` the lanes that
// converged (the others go to the scalar code).
LaneMask project_to_two_axes_lanes(const LM& M, int i, int j, Lanes& a_deg, Lanes& b_deg) {
  Eigen::Matrix3d A[3], B[3];
  axis_rotation_parts(i, A);
  axis_rotation_parts(j, B);
  LM K;
  for (int q = 0; q < 3; ++q) {
    const LM mb = lane_math::times_transposed(M, broadcast(B[q]));
    for (int p = 0; p < 3; ++p) K(p, q) = lane_math::sum_of_products(broadcast(A[p]), mb);
  }
  Lanes a = a_deg * kRadPerDeg, b = b_deg * kRadPerDeg;
  LaneMask active = LaneMask::all(), ok = LaneMask::none();
  for (int iteration = 0; iteration < 12 && any(active); ++iteration) {
    Lanes ca, sa, cb, sb;
    portable::sincos_degrees(a * kDegPerRad, sa, ca);
    portable::sincos_degrees(b * kDegPerRad, sb, cb);
    const Lanes one = 1.0, zero = 0.0;
    const LV u{one, ca, sa}, du{zero, -sa, ca}, ddu{zero, -ca, -sa};
    const LV v{one, cb, sb}, dv{zero, -sb, cb}, ddv{zero, -cb, -sb};
    const LV kv = K * v, kdv = K * dv;
    const Lanes ga = dot(du, kv), gb = dot(u, kdv);
    const Lanes haa = dot(ddu, kv), hbb = dot(u, K * ddv), hab = dot(du, kdv);
    const Lanes det = haa * hbb - hab * hab;
    active = active && haa < zero && det > zero;  // else the scalar code returns false
    const Lanes da = -(hbb * ga - hab * gb) / det, db = -(haa * gb - hab * ga) / det;
    a = select(active, a + da, a);
    b = select(active, b + db, b);
    const LaneMask done = active && (da * da + db * db < Lanes(1e-20));
    a_deg = select(done, a * kDegPerRad, a_deg);
    b_deg = select(done, b * kDegPerRad, b_deg);
    ok = ok || done;
    active = active && !done;
  }
  return ok;
}

// The rotation fitted to h (Kabsch matrix) on every lane: own_frame_rotation's axis frame
// (markers.cpp's axis_frame) refined by Newton. `refined`: the lanes it holds; the others
// need the scalar function.
LM fitted_rotation(const LM& h, const LV& x, const LV& y, LaneMask& refined) {
  const Lanes xx = squared_norm(x);
  const LV ex = x / sqrt(xx);
  const LV yo = y - dot(ex, y) * ex;
  const Lanes yy = squared_norm(yo);
  const LaneMask framed = xx > Lanes(0.0) && yy > 1e-12 * xx;
  const LV ey = yo / sqrt(yy), ez = cross(ex, ey);
  const LM axes_frame{{{ex.x, ey.x, ez.x}, {ex.y, ey.y, ez.y}, {ex.z, ey.z, ez.z}}};
  Quat<Lanes> q = lane_math::quaternion_of(axes_frame);
  refined = refine_rotation_steps(h, q, framed);
  return lane_math::rotation_matrix(q);
}

// ChannelSolver's steps for one bone on every lane, writing each lane's channels to its row.
struct LaneSteps {
  const ChannelSolver& solver;
  double* const* frames;
  const std::uint8_t* fixed;  // constant channels, or null

  // solve_translation.
  LV translation(int k, const LM& parent, const LV& parent_point, const LV& wanted) const {
    const ChannelSolver::BoneSolve& b = solver.bone(k);
    const double cm_per_unit = solver.cm_per_unit();
    const LM frame_world = b.asf_start ? parent * broadcast(b.pre) : parent;
    const LV local = lane_math::transposed_times(frame_world, wanted - parent_point);
    LV realised = broadcast(b.base_cm);
    for (std::size_t i = 0; i < b.dofs.size(); ++i) {
      if (!is_translation(b.dofs[i])) continue;
      const int axis = channel_axis(b.dofs[i]), c = b.first_value + static_cast<int>(i);
      Lanes v = gather(frames, c);
      if (!(fixed && fixed[c])) v = (local[axis] - b.base_cm[axis]) / cm_per_unit, scatter(frames, c, v);
      realised[axis] += v * cm_per_unit;
    }
    return b.asf_start ? parent_point + parent * (broadcast(b.pre) * realised) : parent_point + parent * realised;
  }
  // realised_rotation.
  LM realised_rotation(int k, const LM& parent) const {
    const ChannelSolver::BoneSolve& b = solver.bone(k);
    LM e = lane_identity();
    for (std::size_t q = 0; q < b.matrix_axes.size(); ++q)
      e = e * axis_rotation_lanes(b.matrix_axes[q], gather(frames, b.first_value + b.rotation_slots[q]));
    return ((parent * broadcast(b.pre)) * e) * broadcast(b.post);
  }
  // solve_length (the lanes of a bone with ASF `l` by the scalar function).
  LV length(int k, const LM& world, const LV& start, const LV& wanted) const {
    const ChannelSolver::BoneSolve& b = solver.bone(k);
    if (b.length_slot < 0) return start + world * broadcast(b.vector_cm);
    LV end;
    for (int l = 0; l < kLanes; ++l)
      set_lane(end, l, solver.solve_length(k, lane_of(world, l), lane_of(start, l), lane_of(wanted, l), frames[l], fixed));
    return end;
  }
  // solve_bone_rotation without a hint: three distinct axes, two, one or none on the lanes;
  // constant channels, repeated axes and lanes whose two-axis Newton fails by the scalar code.
  LM bone_rotation(int k, const LM& parent, const LM& wanted_world, bool held) const {
    const ChannelSolver::BoneSolve& b = solver.bone(k);
    const std::vector<int>& axes = b.matrix_axes;
    const std::size_t count = axes.size();
    auto scalar = [&](int l, LM& out) {
      set_lane(out, l, solver.solve_bone_rotation(k, lane_of(parent, l), lane_of(wanted_world, l), frames[l], nullptr,
                                                  held ? fixed : nullptr));
    };
    LM out;
    const bool distinct = count == 3 ? axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2]
                                     : count == 2 ? axes[0] != axes[1] : count < 2;
    if (held || !distinct) {
      for (int l = 0; l < kLanes; ++l) scalar(l, out);
      return out;
    }
    const LM wanted = ((lane_math::times_transposed(broadcast(b.post), parent)) * wanted_world) * broadcast(b.pre);
    auto write = [&](std::size_t q, Lanes degrees) { scatter(frames, b.first_value + b.rotation_slots[q], degrees); };
    Lanes a[3];
    if (count == 3) {
      decompose_three_lanes(wanted, axes[0], axes[1], axes[2], a);
      for (std::size_t q = 0; q < 3; ++q) write(q, a[q]);
      return wanted_world;
    }
    LaneMask ok = LaneMask::all();
    if (count == 1) {
      const int axis = axes[0], j = (axis + 1) % 3, m = (axis + 2) % 3;
      write(0, portable::atan2(wanted(m, j) - wanted(j, m), wanted(j, j) + wanted(m, m)) * kDegPerRad);
    } else if (count == 2) {
      decompose_three_lanes(wanted, axes[0], axes[1], 3 - axes[0] - axes[1], a);
      ok = project_to_two_axes_lanes(wanted, axes[0], axes[1], a[0], a[1]);
      write(0, a[0]);
      write(1, a[1]);
    }
    out = realised_rotation(k, parent);
    for (int l = 0; l < kLanes; ++l)
      if (!lane(ok, l)) scalar(l, out);
    return out;
  }
};

}  // namespace

void MarkerLayout::solve_lanes(const LaneVector* markers, double* const* frames, LaneScratch& scratch) const {
  const Skeleton& s = *skeleton_;
  const bool asf = s.format == SkeletonFormat::Asf;
  scratch.rotation.resize(bone_count());
  scratch.point.resize(point_count_);
  std::vector<LM>& rotation = scratch.rotation;
  std::vector<LV>& point = scratch.point;
  for (std::size_t c = 0; c < constants_.fixed.size(); ++c)
    if (constants_.fixed[c]) scatter(frames, static_cast<int>(c), constants_.value[c]);
  const LaneSteps steps{solver_, frames, constants_.fixed.empty() ? nullptr : constants_.fixed.data()};
  const LM root_parent = lane_identity();
  for (int k = 0; k < bone_count(); ++k) {  // channels_from_markers's steps, in its order
    const Bone& b = s.bones[k];
    const LM& parent = b.parent < 0 ? root_parent : rotation[b.parent];  // a reference: 288 bytes
    if (k == 0 || translates_[k]) {
      point[k] = steps.translation(k, parent, k == 0 ? LV{0.0, 0.0, 0.0} : point[b.parent], markers[k]);
    } else if (!asf) {
      point[k] = point[b.parent] + parent * broadcast(vector_cm_[k]);
    } else if (start_point_[k] >= 0) {
      point[start_point_[k]] = steps.translation(k, parent, point[b.parent], markers[start_point_[k]]);
    }
    if (rotation_fixed_[k]) {
      rotation[k] = steps.realised_rotation(k, parent);
    } else if (axis_marker_[k] >= 0) {
      const LV& pivot = point[pivot_point(k)];
      LM h = broadcast(Eigen::Matrix3d(Eigen::Matrix3d::Zero()));
      for (const Target& target : targets_[k]) {
        const LV d = markers[target.marker] - pivot;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) h(r, c) += d[r] * target.local[c];
      }
      const LV x = markers[axis_marker_[k]] - pivot, y = markers[axis_marker_[k] + 1] - pivot;
      const LV z = cross(x, y) / Lanes(offset_cm_);
      for (int r = 0; r < 3; ++r) h(r, 2) += (0.05 * offset_cm_) * z[r];
      LaneMask refined;
      LM wanted = fitted_rotation(h, x, y, refined);
      for (int l = 0; l < kLanes; ++l)
        if (!lane(refined, l)) set_lane(wanted, l, own_frame_rotation(lane_of(h, l), lane_of(x, l), lane_of(y, l)));
      rotation[k] = steps.bone_rotation(k, parent, wanted, some_rotation_fixed_[k]);
    } else {
      rotation[k] = parent;
    }
    if (asf && k != 0) point[k] = steps.length(k, rotation[k], point[pivot_point(k)], markers[k]);
  }
}

__attribute__((flatten)) void MarkerLayout::solve_lanes_sse2(const LaneVector* markers, double* const* frames,
                                                             LaneScratch& scratch) const {
  solve_lanes(markers, frames, scratch);
}
__attribute__((target("avx2"), flatten)) void MarkerLayout::solve_lanes_avx2(const LaneVector* markers,
                                                                             double* const* frames,
                                                                             LaneScratch& scratch) const {
  solve_lanes(markers, frames, scratch);
}
// The same 4-lane vectors with AVX-512's 32 registers (fewer spills of a bone's matrices):
// a 546-frame BVH motion's decode 2.60 → 2.48 ms. No FMA (-ffp-contract=off): the same bits.
__attribute__((target("avx2,avx512f,avx512vl,avx512dq,avx512bw"), flatten)) void MarkerLayout::solve_lanes_avx512(
    const LaneVector* markers, double* const* frames, LaneScratch& scratch) const {
  solve_lanes(markers, frames, scratch);
}

void MarkerLayout::channels_from_lane_markers(const LaneVector* markers, double* const* frames,
                                              LaneScratch& scratch) const {
  MOCAPZ_EXPECTS(rules_ == SolveRules::Portable, "the lane decoder solves format 3's rules");
  switch (active_simd_target()) {
    case SimdTarget::Avx512: return solve_lanes_avx512(markers, frames, scratch);
    case SimdTarget::Avx2: return solve_lanes_avx2(markers, frames, scratch);
    case SimdTarget::Sse2: return solve_lanes_sse2(markers, frames, scratch);
    case SimdTarget::Scalar: break;
  }
  scratch.frame_markers.resize(marker_count());
  for (int l = 0; l < kLanes; ++l) {
    for (int m = 0; m < marker_count(); ++m) scratch.frame_markers[m] = lane_of(markers[m], l);
    channels_from_markers(scratch.frame_markers.data(), frames[l]);
  }
}

}  // namespace mocapz::codec
