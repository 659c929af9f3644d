#include "fixups.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "mocap/error.hpp"

namespace mocapz::codec {
namespace {

bool has_dofs(const Bone& b) { return !b.dofs.empty(); }

// Whole steps in `change`, within what the stream codes (differences of two of them stay
// below the entropy coder's 2^23): a larger one is left short, and the FK check reports it.
std::int32_t step_count(double change, double step) {
  constexpr double kLimit = 1 << 21;
  return static_cast<std::int32_t>(std::lround(std::clamp(change / step, -kLimit, kLimit)));
}

// Whether bone b has a translation channel (tx ty tz) that is not constant.
bool translation_changes(const Skeleton& s, int b, const std::vector<int>& offsets, const std::uint8_t* fixed) {
  const Bone& bone = s.bones[b];
  for (std::size_t i = 0; i < bone.dofs.size(); ++i)
    if (is_translation(bone.dofs[i]) && !(fixed && fixed[offsets[b] + i])) return true;
  return false;
}

// Per joint point (fk.hpp), the bone whose channels move it: ASF the nearest
// ancestor-or-self with dofs (a bone's end is turned by its own rotation), for a start point
// its bone when that bone's translation changes, else as its parent's end; BVH the joint
// itself when its position channels change, else the nearest strict ancestor with dofs (a
// joint sits where its parent's rotation puts it); the root moves itself.
std::vector<int> responsible_bones(const Skeleton& s, const std::uint8_t* fixed = nullptr) {
  const std::vector<int> offsets = s.channel_offsets();
  const std::vector<int> start = start_points(s);
  std::vector<int> r(static_cast<std::size_t>(joint_point_count(s)), 0);
  for (std::size_t b = 1; b < s.bones.size(); ++b) {
    const int p = s.bones[b].parent;
    if (s.format == SkeletonFormat::Asf)
      r[b] = has_dofs(s.bones[b]) ? static_cast<int>(b) : r[p];
    else if (translation_changes(s, static_cast<int>(b), offsets, fixed))  // a BVH joint moving itself
      r[b] = static_cast<int>(b);
    else
      r[b] = has_dofs(s.bones[p]) ? p : r[p];
  }
  for (std::size_t b = 1; b < s.bones.size(); ++b) {
    if (start[b] < 0) continue;
    r[start[b]] = translation_changes(s, static_cast<int>(b), offsets, fixed) ? static_cast<int>(b) : r[s.bones[b].parent];
  }
  return r;
}

constexpr int kAimLevels = 3;
constexpr int kSearchRounds = 16;
constexpr int kSearchLevels = 5;

// The point bone k turns about: BVH its joint, an ASF bone its start (its start point when
// it translates, else its parent's end; the root: its own point). `start` is start_points(s).
int pivot_point(const Skeleton& s, const std::vector<int>& start, int k) {
  return s.format == SkeletonFormat::Bvh || k == 0 ? k : start[k] >= 0 ? start[k] : s.bones[k].parent;
}

bool rotates(const Bone& b) { return std::any_of(b.dofs.begin(), b.dofs.end(), is_rotation); }

// Per joint point, the nearest bone whose rotation turns it: ASF a bone's end its own bone or
// an ancestor, a start point (and BVH, every joint) a strict ancestor; -1 if none turns.
std::vector<int> turning_bones(const Skeleton& s) {
  const std::vector<int> start = start_points(s);
  std::vector<int> turner(static_cast<std::size_t>(joint_point_count(s)), -1);
  auto nearest = [&](int k) {
    while (k >= 0 && !rotates(s.bones[k])) k = s.bones[k].parent;
    return k;
  };
  for (std::size_t b = 0; b < s.bones.size(); ++b) {
    const int parent = s.bones[b].parent;
    turner[b] = s.format == SkeletonFormat::Asf ? nearest(static_cast<int>(b)) : nearest(parent);
    if (start[b] >= 0) turner[start[b]] = nearest(parent);
  }
  return turner;
}

}  // namespace

std::vector<double> fixup_steps(const Skeleton& s, const CodecSettings& settings, int refinement) {
  // Formats 1–3 (fixup_step_fraction 0): a quarter of the slack (1 − trigger) · tolerance.
  const double step_cm = settings.fixup_step_fraction > 0
                             ? settings.fixup_step_fraction * settings.tolerance_cm
                             : (1.0 - settings.fixup_trigger_fraction) * settings.tolerance_cm / 4.0;
  // The bone whose rotation moves each point: ASF as responsible_bones; BVH the nearest
  // strict ancestor that turns (a joint with position channels is turned by its parent too).
  std::vector<int> turner = responsible_bones(s);
  turner.resize(s.bones.size());
  for (std::size_t b = 1; s.format == SkeletonFormat::Bvh && b < s.bones.size(); ++b) {
    const int p = s.bones[b].parent;
    const bool turns = p == 0 || std::any_of(s.bones[p].dofs.begin(), s.bones[p].dofs.end(), is_rotation);
    turner[b] = turns ? p : turner[p];
  }
  // Rest pose points (BVH joints at their OFFSET), and each bone's pivot (ASF: its start,
  // BVH: the joint).
  const std::vector<double> rest_values = rest_frame(s);
  const std::vector<int> start = start_points(s);
  Pose rest;
  ForwardKinematics(s).compute(rest_values.data(), rest);
  std::vector<double> lever(s.bones.size(), 1.0);  // cm; at least 1 cm
  for (std::size_t b = 0; b < s.bones.size(); ++b) {
    const int k = turner[b];
    const int pivot = pivot_point(s, start, k);
    lever[k] = std::max(lever[k], (rest.position[b] - rest.position[pivot]).norm());
  }
  std::vector<double> steps;
  const double finer = std::ldexp(1.0, -refinement);
  for (std::size_t k = 0; k < s.bones.size(); ++k) {
    for (Channel c : s.bones[k].dofs) {
      if (is_rotation(c)) {
        const double deg = step_cm / (lever[k] * std::numbers::pi / 180.0);
        steps.push_back(std::clamp(deg, 1e-4, 5.0) * finer);
      } else {
        steps.push_back(step_cm / s.cm_per_unit * finer);
      }
    }
  }
  return steps;
}

void apply_fixups(const std::vector<FixUp>& fixups, const std::vector<double>& steps, int channel_count,
                  double* values, const std::vector<int>& offsets) {
  apply_fixups(fixups, steps, channel_count, values, offsets, 0, std::numeric_limits<int>::max());
}

void apply_fixups(const std::vector<FixUp>& fixups, const std::vector<double>& steps, int channel_count,
                  double* values, const std::vector<int>& offsets, int first_frame, int frame_count) {
  // Fix-ups are in frame order: the window's are one stretch of them.
  auto begin = std::lower_bound(fixups.begin(), fixups.end(), first_frame,
                                [](const FixUp& f, int frame) { return f.frame < frame; });
  for (auto it = begin; it != fixups.end() && it->frame - first_frame < frame_count; ++it) {
    const FixUp& f = *it;
    double* v = values + std::size_t(f.frame - first_frame) * channel_count + offsets[f.bone];
    for (std::size_t i = 0; i < f.delta.size(); ++i) v[i] = v[i] + f.delta[i] * steps[offsets[f.bone] + i];
  }
}

FixUpFinder::FixUpFinder(const Skeleton& skeleton, const CodecSettings& settings, const ConstantChannels* constants,
                         int refinement)
    : skeleton_(skeleton),
      fk_(skeleton),
      solver_(skeleton),
      steps_(fixup_steps(skeleton, settings, refinement)),
      offsets_(skeleton.channel_offsets()),
      channels_(skeleton.channel_count()),
      fixed_(constants && constants->any() ? constants->fixed : std::vector<std::uint8_t>(skeleton.channel_count(), 0)),
      any_fixed_(constants && constants->any()),
      responsible_(responsible_bones(skeleton, fixed_.data())),
      tolerance_cm_(settings.tolerance_cm),
      trigger_cm_(settings.tolerance_cm * settings.fixup_trigger_fraction) {
  // A bone's channels move its descendants' points, and its own (ASF: its end, and its start
  // when it translates; the root and BVH joints with position channels: their translation).
  const int n = static_cast<int>(skeleton.bones.size());
  const std::vector<int> start = start_points(skeleton);
  moved_points_.resize(n);
  for (int b = 0; b < n; ++b) {
    const bool own = skeleton.format == SkeletonFormat::Asf || b == 0 || has_translation(skeleton.bones[b]);
    for (int a = own ? b : skeleton.bones[b].parent; a >= 0; a = skeleton.bones[a].parent) {
      moved_points_[a].push_back(b);
      if (start[b] >= 0) moved_points_[a].push_back(start[b]);
    }
  }
  start_point_ = start;
  subtree_.resize(n);
  for (int b = 0; b < n; ++b)
    for (int a = b; a >= 0; a = skeleton.bones[a].parent) subtree_[a].push_back(b);
  point_bone_.resize(joint_point_count(skeleton));
  for (int b = 0; b < n; ++b) {
    point_bone_[b] = b;
    if (start[b] >= 0) point_bone_[start[b]] = b;
  }
  dirty_.assign(n, 1);
  turner_ = turning_bones(skeleton);
  pivot_.resize(n);
  for (int k = 0; k < n; ++k) pivot_[k] = pivot_point(skeleton, start, k);
  fk_.resize(pose_);
  locals_.resize(n);
  stale_.assign(n, 1);
  errors_.assign(pose_.position.size(), 0.0);
}

void FixUpFinder::mark_changed(int bone) {
  stale_[bone] = 1;
  for (int b : subtree_[bone]) dirty_[b] = 1;
}

void FixUpFinder::mark_all_stale() {
  std::fill(stale_.begin(), stale_.end(), 1);
  std::fill(dirty_.begin(), dirty_.end(), 1);
}

void FixUpFinder::place(int k) {
  if (stale_[k]) fk_.local(k, values_, locals_[k]);
  stale_[k] = dirty_[k] = 0;
  fk_.place(k, locals_[k], pose_);
  measure(k);
}

void FixUpFinder::measure(int k) {
  errors_[k] = (pose_.position[k] - original_->position[k]).norm();
  if (const int s = start_point_[k]; s >= 0) errors_[s] = (pose_.position[s] - original_->position[s]).norm();
}

void FixUpFinder::ensure_placed(int k) {
  if (!dirty_[k]) return;
  if (const int parent = skeleton_.bones[k].parent; parent >= 0) ensure_placed(parent);
  place(k);
}

double FixUpFinder::point_error(int point) {
  ensure_placed(point_bone_[point]);
  return errors_[point];
}

double FixUpFinder::worst_error() {
  for (int k = 0; k < fk_.bone_count(); ++k)  // parents first: each finds its parent placed
    if (dirty_[k]) place(k);
  return *std::max_element(errors_.begin(), errors_.end());
}

void FixUpFinder::correct_bone(int k, const Pose& original, const double* base, double* values,
                               std::vector<std::int32_t>& delta, const Eigen::Matrix3d& target) {
  const Bone& bone = skeleton_.bones[k];
  if (bone.parent >= 0) ensure_placed(bone.parent);  // all the solve reads of the pose
  std::vector<double>& trial = trial_;
  trial.assign(values, values + channels_);
  const Eigen::Matrix3d parent = bone.parent < 0 ? Eigen::Matrix3d::Identity() : pose_.rotation[bone.parent];
  // Without constants the solver takes its unconstrained path (the common case, per call).
  const Eigen::Matrix3d turned =
      solver_.solve_bone_rotation(k, parent, target, trial.data(), values, any_fixed_ ? fixed_.data() : nullptr);
  const Eigen::Vector3d parent_point = bone.parent < 0 ? Eigen::Vector3d::Zero() : pose_.position[bone.parent];
  if (bone.parent < 0 || (skeleton_.format == SkeletonFormat::Bvh && has_translation(bone))) {
    // Its translation: its point onto the original's, under its parent as decoded now.
    solver_.solve_translation(k, parent, parent_point, original.position[k], trial.data());
  } else if (skeleton_.format == SkeletonFormat::Asf) {
    // ASF: its start onto the original's, then its `l` puts its end nearest the original's.
    const Eigen::Vector3d start =
        start_point_[k] < 0 ? parent_point
                            : solver_.solve_translation(k, parent, parent_point, original.position[start_point_[k]], trial.data());
    if (has_length(bone)) solver_.solve_length(k, turned, start, original.position[k], trial.data());
  }
  delta.resize(bone.dofs.size(), 0);
  for (std::size_t i = 0; i < bone.dofs.size(); ++i) {
    const int c = offsets_[k] + static_cast<int>(i);
    if (fixed_[c]) continue;  // stored exactly
    delta[i] = step_count(trial[c] - base[c], steps_[c]);
    values[c] = base[c] + delta[i] * steps_[c];  // exactly what apply_fixups computes
  }
  mark_changed(k);
}

void FixUpFinder::aim_at_bad_points(const Pose& original, const double* base, double* values,
                                    std::vector<std::vector<std::int32_t>>& delta) {
  // A point still out after every bone matched the original's rotations is where its
  // ancestors' rounding piled up along the chain (fingers, toes, the head): its turning bone
  // is turned by the smallest rotation that puts the point onto the original's from where
  // the bone's pivot is now. Kept only when the worst error improves.
  const double before = worst_error();
  const std::vector<double> kept(values, values + channels_);
  const std::vector<std::vector<std::int32_t>> kept_delta = delta;
  for (int b = 0; b < static_cast<int>(errors_.size()); ++b) {
    // A bone with fewer than three rotation dofs may not turn the way needed (CMU's wrists
    // twist only, its fingers bend about one axis): then the next turning bone up, up to
    // kAimLevels of them, until the point is in.
    int k = turner_[b];
    for (int level = 0; level < kAimLevels && k >= 0 && point_error(b) > trigger_cm_; ++level) {
      const int pivot = pivot_[k];
      ensure_placed(point_bone_[pivot]);
      const Eigen::Vector3d from = original.position[b] - original.position[pivot];
      const Eigen::Vector3d to = original.position[b] - pose_.position[pivot];
      if (from.norm() > 1e-6 && to.norm() > 1e-6) {
        const Eigen::Matrix3d turn = Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
        correct_bone(k, original, base, values, delta[k], turn * original.rotation[k]);
      }
      k = k == 0 ? -1 : turner_[pivot];
    }
  }
  if (worst_error() < before) return;
  std::copy(kept.begin(), kept.end(), values);
  delta = kept_delta;
  mark_all_stale();
  worst_error();
}

void FixUpFinder::step_search(const double* base, double* values, std::vector<std::vector<std::int32_t>>& delta) {
  // What is left is a point out by a few percent: the rounding of its chain. One step up or
  // down on one channel of the bones that turn the worst point, the move that lowers the
  // worst error most, while one does (a frame left out makes its whole motion use finer
  // steps: formats carry one refinement per motion).
  for (int round = 0; round < kSearchRounds; ++round) {
    const double worst = worst_error();
    if (worst <= trigger_cm_) return;
    const int b = static_cast<int>(std::max_element(errors_.begin(), errors_.end()) - errors_.begin());
    double best = worst;
    int best_bone = -1, best_channel = 0, best_move = 0;
    for (int k = turner_[b], level = 0; k >= 0 && level < kSearchLevels; ++level, k = k == 0 ? -1 : turner_[pivot_[k]]) {
      delta[k].resize(skeleton_.bones[k].dofs.size(), 0);
      for (std::size_t i = 0; i < delta[k].size(); ++i) {
        const int c = offsets_[k] + static_cast<int>(i);
        if (fixed_[c]) continue;
        for (const int move : {-1, 1}) {
          values[c] = base[c] + (delta[k][i] + move) * steps_[c];
          mark_changed(k);
          if (const double e = worst_error(); e < best) {
            best = e;
            best_bone = k, best_channel = static_cast<int>(i), best_move = move;
          }
          values[c] = base[c] + delta[k][i] * steps_[c];
          mark_changed(k);
        }
      }
    }
    if (best_bone < 0) return;
    const int c = offsets_[best_bone] + best_channel;
    delta[best_bone][best_channel] += best_move;
    values[c] = base[c] + delta[best_bone][best_channel] * steps_[c];
    mark_changed(best_bone);
  }
  worst_error();
}

bool FixUpFinder::fix_frame(int frame, const Pose& original, const ForwardKinematics::Placed& placed, double* decoded,
                            std::vector<FixUp>& out, std::vector<double>* final_errors, const double* original_values) {
  MOCAPZ_EXPECTS(placed.locals.size() == locals_.size(), "the decoded frame's FK with every bone's local transform");
  values_ = decoded;
  original_ = &original;
  // The frame as placed: every bone up to date, its errors measured.
  pose_.rotation = placed.pose.rotation;
  pose_.position = placed.pose.position;
  locals_ = placed.locals;
  std::fill(stale_.begin(), stale_.end(), 0);
  std::fill(dirty_.begin(), dirty_.end(), 0);
  for (int k = 0; k < fk_.bone_count(); ++k) measure(k);
  const std::vector<double>& errors = errors_;
  const auto finish = [&](bool ok) {
    if (final_errors) *final_errors = errors_;
    return ok;
  };
  if (worst_error() <= trigger_cm_) return finish(true);
  const int n = static_cast<int>(skeleton_.bones.size());
  // The frame's working arrays are members, so a frame allocates nothing once warm.
  std::vector<double>& base = base_;
  base.assign(decoded, decoded + channels_);
  std::vector<std::vector<std::int32_t>>& delta = delta_;
  delta.resize(n);
  for (std::vector<std::int32_t>& d : delta) d.clear();
  // Passes widen the net: first the bones that move a bad point, then also their ancestors.
  for (int pass = 0; pass < 4; ++pass) {
    std::vector<char>& marked = marked_;
    marked.assign(n, 0);
    bool any = false;
    for (int b = 0; b < static_cast<int>(errors.size()); ++b) {
      if (errors[b] <= trigger_cm_) continue;
      int k = responsible_[b];
      marked[k] = any = true;
      for (int up = 0; up < pass && k != 0; ++up) {
        k = responsible_[skeleton_.bones[k].parent];
        marked[k] = 1;
      }
    }
    if (!any) break;
    for (int k = 0; k < n; ++k) {
      if (!marked[k] || !has_dofs(skeleton_.bones[k])) continue;
      // An ancestor's correction may already have brought this bone's points in (placed
      // only as far as it takes to find one still out).
      const bool still_bad = std::any_of(moved_points_[k].begin(), moved_points_[k].end(),
                                         [&](int p) { return point_error(p) > trigger_cm_; });
      if (still_bad) correct_bone(k, original, base.data(), decoded, delta[k], original.rotation[k]);
    }
    worst_error();
  }
  // In, but past the trigger: single steps while they bring the worst point back under it
  // (the slack an AMC/BVH writer's rounding needs: extract keeps the source's digits only
  // where the stored error plus the rounding's stays within the tolerance).
  if (const double worst = *std::max_element(errors.begin(), errors.end()); worst > trigger_cm_ && worst <= tolerance_cm_)
    step_search(base.data(), decoded, delta);
  // Last resort: every bone, root to leaves.
  if (*std::max_element(errors.begin(), errors.end()) > tolerance_cm_) {
    for (int k = 0; k < n; ++k)
      if (has_dofs(skeleton_.bones[k])) correct_bone(k, original, base.data(), decoded, delta[k], original.rotation[k]);
    worst_error();
  }
  // Then aim what is still out.
  if (*std::max_element(errors.begin(), errors.end()) > tolerance_cm_) aim_at_bad_points(original, base.data(), decoded, delta);
  if (*std::max_element(errors.begin(), errors.end()) > tolerance_cm_) step_search(base.data(), decoded, delta);
  // Then the original channels, quantised to the fix-up steps (FK-checked below like all),
  // when that is better.
  if (original_values && *std::max_element(errors.begin(), errors.end()) > tolerance_cm_) {
    const std::vector<double> corrected(decoded, decoded + channels_);
    const std::vector<std::vector<std::int32_t>> corrected_delta = delta;
    const double corrected_worst = *std::max_element(errors.begin(), errors.end());
    for (int k = 0; k < n; ++k) {
      delta[k].assign(skeleton_.bones[k].dofs.size(), 0);
      for (std::size_t i = 0; i < delta[k].size(); ++i) {
        const int c = offsets_[k] + static_cast<int>(i);
        if (fixed_[c]) continue;
        delta[k][i] = step_count(original_values[c] - base[c], steps_[c]);
        decoded[c] = base[c] + delta[k][i] * steps_[c];
      }
    }
    mark_all_stale();
    if (worst_error() >= corrected_worst) {
      std::copy(corrected.begin(), corrected.end(), decoded);
      delta = corrected_delta;
      mark_all_stale();
      worst_error();
    }
  }
  for (int k = 0; k < n; ++k) {
    if (std::any_of(delta[k].begin(), delta[k].end(), [](std::int32_t d) { return d != 0; }))
      out.push_back({frame, k, delta[k]});
  }
  return finish(*std::max_element(errors.begin(), errors.end()) <= tolerance_cm_);
}

}  // namespace mocapz::codec
