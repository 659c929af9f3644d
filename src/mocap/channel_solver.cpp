#include "mocap/channel_solver.hpp"

#include <algorithm>
#include <cmath>

#include "mocap/rotation.hpp"

namespace mocapz {

ChannelSolver::ChannelSolver(const Skeleton& skeleton, AngleMath math)
    : math_(math),
      format_(skeleton.format),
      channel_count_(skeleton.channel_count()),
      cm_per_unit_(skeleton.cm_per_unit) {
  std::vector<BoneRest> rests = bone_rests(skeleton);
  for (std::size_t k = 0; k < rests.size(); ++k) {
    const Bone& b = skeleton.bones[k];
    BoneSolve s;
    static_cast<BoneRest&>(s) = std::move(rests[k]);
    for (std::size_t i = 0; i < b.dofs.size(); ++i)
      if (is_rotation(b.dofs[i])) s.rotation_slots.push_back(static_cast<int>(i));
    // ASF applies listed rotations about fixed axes: matrix order is the reverse.
    if (format_ == SkeletonFormat::Asf) std::reverse(s.rotation_slots.begin(), s.rotation_slots.end());
    for (int slot : s.rotation_slots) s.matrix_axes.push_back(channel_axis(b.dofs[slot]));
    s.asf_start = format_ == SkeletonFormat::Asf && k != 0;
    for (std::size_t i = 0; i < b.dofs.size(); ++i)
      if (is_length(b.dofs[i])) s.length_slot = static_cast<int>(i);
    bones_.push_back(std::move(s));
  }
  rotation_weight_.assign(std::size_t(channel_count_), 0.0);
  for (const BoneSolve& b : bones_)
    if (!b.matrix_axes.empty())
      for (const int slot : b.rotation_slots) rotation_weight_[std::size_t(b.first_value + slot)] = 1.0;
}

namespace {

// The whole turn nearest to `hint` (degrees): the same rotation, continuous with it.
double near(double degrees, double hint) { return degrees + 360.0 * std::round((hint - degrees) / 360.0); }

// Angle (degrees) about `axis` that turns u's part across the axis onto v's.
double turn_between(const Eigen::Vector3d& u, const Eigen::Vector3d& v, int axis, AngleMath math) {
  const int j = (axis + 1) % 3, k = (axis + 2) % 3;
  return (atan2_with(math, v[k], v[j]) - atan2_with(math, u[k], u[j])) * kDegPerRad;
}

// Euler angles of M = E(angles) in matrix order with some angles fixed (their values given):
// the free ones solved around them. Peels fixed rotations off either end; a fixed middle of
// three (A·B·C, B known) takes A's angle from where M sends C's axis, then C's.
void solve_with_fixed(const Eigen::Matrix3d& m, std::span<const int> axes, std::span<double> angles,
                      const bool* fixed, std::span<const double> hint, AngleMath math) {
  std::size_t first = 0, last = axes.size();  // the free angles are within [first, last)
  Eigen::Matrix3d rest = m;
  while (first < last && fixed[first]) rest = axis_rotation(axes[first], angles[first], math).transpose() * rest, ++first;
  while (last > first && fixed[last - 1]) rest = rest * axis_rotation(axes[last - 1], angles[last - 1], math).transpose(), --last;
  const std::size_t n = last - first;
  if (n == 0) return;
  if (!(n == 3 && fixed[first + 1])) {  // the ends are free: nothing fixed in between
    matrix_to_euler(rest, axes.subspan(first, n), angles.subspan(first, n),
                    hint.empty() ? std::span<const double>() : hint.subspan(first, n), math);
    return;
  }
  // n == 3 with the middle fixed: rest = A(α)·B·C(γ).
  const int a = axes[first], b = axes[first + 1], c = axes[first + 2];
  const Eigen::Matrix3d B = axis_rotation(b, angles[first + 1], math);
  const Eigen::Vector3d ec = Eigen::Vector3d::Unit(c);
  double alpha = turn_between(B * ec, rest * ec, a, math);
  double gamma = project_to_axis((axis_rotation(a, alpha, math) * B).transpose() * rest, c, math);
  if (!hint.empty()) alpha = near(alpha, hint[first]), gamma = near(gamma, hint[first + 2]);
  angles[first] = alpha;
  angles[first + 2] = gamma;
}

}  // namespace

Eigen::Matrix3d ChannelSolver::solve_bone_rotation(int bone, const Eigen::Matrix3d& parent,
                                                   const Eigen::Matrix3d& wanted_world, double* frame,
                                                   const double* hint, const std::uint8_t* fixed) const {
  const BoneSolve& b = bones_[bone];
  // Local rotation wanted: ASF G = P·C·M·C⁻¹ → M = C⁻¹·Pᵀ·G·C; BVH W = P·R → R = Pᵀ·W.
  const Eigen::Matrix3d wanted = b.post * parent.transpose() * wanted_world * b.pre;
  const std::size_t n = b.matrix_axes.size();
  double angles[3], hints[3];
  bool held[3] = {false, false, false}, any_held = false;
  for (std::size_t q = 0; q < n; ++q) {
    const int slot = b.first_value + b.rotation_slots[q];
    hints[q] = hint ? hint[slot] : 0.0;
    held[q] = fixed && fixed[slot];
    any_held = any_held || held[q];
    angles[q] = frame[slot];
  }
  const std::span<const int> axes(b.matrix_axes.data(), n);
  const std::span<const double> hint_span = hint ? std::span<const double>(hints, n) : std::span<const double>();
  if (any_held)
    solve_with_fixed(wanted, axes, std::span<double>(angles, n), held, hint_span, math_);
  else
    matrix_to_euler(wanted, axes, std::span<double>(angles, n), hint_span, math_);
  for (std::size_t q = 0; q < n; ++q) frame[b.first_value + b.rotation_slots[q]] = angles[q];
  // Three distinct axes represent any rotation exactly: what is realised is what was wanted.
  if (!any_held && n == 3 && axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2]) return wanted_world;
  return realised_rotation(bone, parent, frame);
}

Eigen::Vector3d ChannelSolver::solve_translation(int bone, const Eigen::Matrix3d& parent_world,
                                                 const Eigen::Vector3d& parent_point, const Eigen::Vector3d& wanted_cm,
                                                 double* frame, const std::uint8_t* fixed) const {
  const BoneSolve& b = bones_[bone];
  // In the parent's frame: p = p_parent + W_parent·(base + t) (the ASF root: position + t;
  // other ASF bones: start = parent end + G_parent·C·t).
  const Eigen::Matrix3d frame_world = b.asf_start ? Eigen::Matrix3d(parent_world * b.pre) : parent_world;
  const Eigen::Vector3d local = frame_world.transpose() * (wanted_cm - parent_point);
  Eigen::Vector3d realised = b.base_cm;
  for (std::size_t i = 0; i < b.dofs.size(); ++i) {
    if (!is_translation(b.dofs[i])) continue;
    const int axis = channel_axis(b.dofs[i]);
    double& v = frame[b.first_value + i];
    if (!(fixed && fixed[b.first_value + i])) v = (local[axis] - b.base_cm[axis]) / cm_per_unit_;
    realised[axis] += v * cm_per_unit_;
  }
  // The same operations as ForwardKinematics, so the point is bit-identical to its.
  return b.asf_start ? Eigen::Vector3d(parent_point + parent_world * (b.pre * realised))
                     : Eigen::Vector3d(parent_point + parent_world * realised);
}

Eigen::Vector3d ChannelSolver::solve_length(int bone, const Eigen::Matrix3d& world, const Eigen::Vector3d& start,
                                            const Eigen::Vector3d& wanted_cm, double* frame,
                                            const std::uint8_t* fixed) const {
  const BoneSolve& b = bones_[bone];
  if (b.length_slot < 0) return start + world * b.vector_cm;
  double& l = frame[b.first_value + b.length_slot];
  const double dir2 = b.length_dir_cm.squaredNorm();
  if (!(fixed && fixed[b.first_value + b.length_slot]) && dir2 > 0)
    l = (world.transpose() * (wanted_cm - start) - b.vector_cm).dot(b.length_dir_cm) / dir2;
  return start + world * (b.vector_cm + l * b.length_dir_cm);
}

Eigen::Matrix3d ChannelSolver::realised_rotation(int bone, const Eigen::Matrix3d& parent_world, const double* frame) const {
  const BoneSolve& b = bones_[bone];
  const std::size_t n = b.matrix_axes.size();
  double angles[3];
  for (std::size_t q = 0; q < n; ++q) angles[q] = frame[b.first_value + b.rotation_slots[q]];
  return parent_world * b.pre *
         euler_to_matrix(std::span<const int>(b.matrix_axes.data(), n), std::span<const double>(angles, n), math_) *
             b.post;
}

void ChannelSolver::continue_angles(const double* previous, double* run, int count) const {
  std::vector<EulerContinuation> branches(bones_.size());
  nearest_branches(previous, run, nullptr, branches.data());
  apply_branches(branches.data(), run, count);
}

void ChannelSolver::nearest_branches(const double* reference, const double* frame, const std::uint8_t* fixed,
                                     EulerContinuation* per_bone) const {
  for (std::size_t k = 0; k < bones_.size(); ++k) {
    const BoneSolve& b = bones_[k];
    const std::size_t n = b.matrix_axes.size();
    per_bone[k] = {};
    if (n == 0) continue;
    const std::vector<int>& axes = b.matrix_axes;
    double angles[3], hint[3];
    bool any_fixed = false;
    for (std::size_t q = 0; q < n; ++q) {
      const int c = b.first_value + b.rotation_slots[q];
      angles[q] = frame[c];
      hint[q] = reference[c];
      any_fixed = any_fixed || (fixed && fixed[c]);
    }
    const bool three = !any_fixed && n == 3 && axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2];
    per_bone[k] = euler_continuation(std::span<const double>(angles, n), std::span<const double>(hint, n), three);
    for (std::size_t q = 0; q < n; ++q)
      if (fixed && fixed[b.first_value + b.rotation_slots[q]]) per_bone[k].turns[q] = 0;
  }
}

namespace {

// One bone's N rotation channels (at `slot`) of frame `v` made continuous with the frame
// before, `previous` (as it stands: made continuous itself). N is a template argument so that
// the angles live in registers.
template <std::size_t N>
void continue_bone(double* v, const double* previous, const int* slot, const bool* held, bool three) {
  double angles[N], hint[N];
  for (std::size_t q = 0; q < N; ++q) angles[q] = v[slot[q]], hint[q] = previous[slot[q]];
  // Most frames: every angle within 90° in all of the hint, so no whole turn, and the
  // other branch (two angles 180° off) is at least 270° away: euler_continuation would
  // change nothing, and is skipped (the same numbers).
  double near = 0;
  for (std::size_t q = 0; q < N; ++q) near += std::abs(hint[q] - angles[q]);
  if (near < 90.0) return;
  EulerContinuation c = euler_continuation(std::span<const double>(angles, N), std::span<const double>(hint, N), three);
  for (std::size_t q = 0; q < N; ++q)
    if (held[q]) c.turns[q] = 0;
  if (c.flip || c.turns[0] != 0 || c.turns[1] != 0 || c.turns[2] != 0) {
    apply_continuation(c, std::span<double>(angles, N));
    for (std::size_t q = 0; q < N; ++q) v[slot[q]] = angles[q];
  }
}

// A bone's rotation channels as continue_bone takes them.
struct ContinuedBone {
  std::size_t n;
  int slot[3];
  bool held[3];
  bool three;
};

}  // namespace

void ChannelSolver::make_continuous(double* frames, int count, const std::uint8_t* fixed) const {
  std::vector<ContinuedBone> bones;
  bones.reserve(bones_.size());
  for (const BoneSolve& b : bones_) {
    const std::size_t n = b.matrix_axes.size();
    if (n == 0) continue;
    const std::vector<int>& axes = b.matrix_axes;
    ContinuedBone c{n, {0, 0, 0}, {false, false, false}, false};
    bool any_fixed = false;
    for (std::size_t q = 0; q < n; ++q) {
      c.slot[q] = b.first_value + b.rotation_slots[q];
      c.held[q] = fixed && fixed[c.slot[q]];
      any_fixed = any_fixed || c.held[q];
    }
    c.three = !any_fixed && n == 3 && axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2];
    bones.push_back(c);
  }
  // A frame whose rotations moved by less than 90° in all from the frame before is one where
  // every bone's sum (continue_bone's `near`) is below 90° too, so no bone changes it. (Bounded
  // a little below 90°: the sums, taken in another order, round differently.)
  const std::vector<double>& rotation = rotation_weight_;
  constexpr double kStill = 90.0 * (1 - 1e-9);
  const std::size_t stride = static_cast<std::size_t>(channel_count_);
  for (int f = 1; f < count; ++f) {
    double* v = frames + std::size_t(f) * stride;
    const double* previous = v - stride;
    // In four sums, so that the adds do not wait on each other. NaN if any value is: then
    // every bone looks for itself.
    double sum[4] = {0, 0, 0, 0};
    std::size_t c = 0;
    for (; c + 4 <= stride; c += 4)
      for (std::size_t k = 0; k < 4; ++k) sum[k] += rotation[c + k] * std::abs(v[c + k] - previous[c + k]);
    for (; c < stride; ++c) sum[0] += rotation[c] * std::abs(v[c] - previous[c]);
    if ((sum[0] + sum[1]) + (sum[2] + sum[3]) < kStill) continue;
    for (const ContinuedBone& b : bones) {
      if (b.n == 3) continue_bone<3>(v, previous, b.slot, b.held, b.three);
      else if (b.n == 2) continue_bone<2>(v, previous, b.slot, b.held, b.three);
      else continue_bone<1>(v, previous, b.slot, b.held, b.three);
    }
  }
}

void ChannelSolver::apply_branches(const EulerContinuation* per_bone, double* frames, int count) const {
  for (std::size_t k = 0; k < bones_.size(); ++k) {
    const BoneSolve& b = bones_[k];
    const EulerContinuation& c = per_bone[k];
    const std::size_t n = b.matrix_axes.size();
    if (n == 0 || (!c.flip && c.turns[0] == 0 && c.turns[1] == 0 && c.turns[2] == 0)) continue;
    for (int f = 0; f < count; ++f) {
      double* v = frames + std::size_t(f) * channel_count_ + b.first_value;
      double angles[3];
      for (std::size_t q = 0; q < n; ++q) angles[q] = v[b.rotation_slots[q]];
      apply_continuation(c, std::span<double>(angles, n));
      for (std::size_t q = 0; q < n; ++q) v[b.rotation_slots[q]] = angles[q];
    }
  }
}

void ChannelSolver::solve(const Pose& target, double* frame, const double* hint) const {
  std::vector<Eigen::Matrix3d> realised(bones_.size());
  std::vector<Eigen::Vector3d> realised_position(bones_.size());
  for (std::size_t k = 0; k < bones_.size(); ++k) {
    const BoneSolve& b = bones_[k];
    const Eigen::Matrix3d parent = b.parent < 0 ? Eigen::Matrix3d::Identity() : realised[b.parent];
    realised[k] = solve_bone_rotation(static_cast<int>(k), parent, target.rotation[k], frame, hint);

    // Translation channels (the root, BVH joints with position channels); the realised point,
    // exactly as ForwardKinematics computes it, for the children.
    const Eigen::Vector3d parent_position = b.parent < 0 ? Eigen::Vector3d::Zero() : realised_position[b.parent];
    if (b.parent < 0 || format_ == SkeletonFormat::Bvh) {
      realised_position[k] = solve_translation(static_cast<int>(k), parent, parent_position, target.position[k], frame);
      continue;
    }
    const Eigen::Vector3d start =
        b.start_point < 0 ? parent_position
                          : solve_translation(static_cast<int>(k), parent, parent_position, target.position[b.start_point], frame);
    realised_position[k] = solve_length(static_cast<int>(k), realised[k], start, target.position[k], frame);
  }
}

}  // namespace mocapz
