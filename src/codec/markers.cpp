#include "codec/markers.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "mocap/rotation.hpp"

namespace mocapz::codec {

std::string topology_key(const Skeleton& skeleton) {
  std::string key = skeleton.format == SkeletonFormat::Asf ? "asf" : "bvh";
  for (const Bone& b : skeleton.bones) {
    key += ';' + b.name + '<' + std::to_string(b.parent) + ':';
    for (Channel c : b.dofs) key += channel_name_asf(c);
  }
  return key;
}

namespace {
bool has_rotation(const Bone& b) {
  for (Channel c : b.dofs)
    if (is_rotation(c)) return true;
  return false;
}

// Rest pose (rotations 0, constant translations at their value): every rotation is the
// identity, so rest vectors are local.
Pose rest_pose(const Skeleton& s, const std::vector<int>& first_value, const ConstantChannels& constants) {
  const int n = static_cast<int>(s.bones.size());
  std::vector<double> rest_values = rest_frame(s);
  for (int k = 0; k < n; ++k)
    for (std::size_t i = 0; i < s.bones[k].dofs.size(); ++i) {
      const int c = first_value[k] + static_cast<int>(i);
      if (!is_rotation(s.bones[k].dofs[i]) && constants.is_fixed(c)) rest_values[c] = constants.value[c];
    }
  Pose rest;
  ForwardKinematics(s).compute(rest_values.data(), rest);
  return rest;
}
// The rotation whose x axis points along `x` and whose y axis is `y` made orthogonal to it
// (Gram–Schmidt): exact when both markers are, and a start from which one or two Newton steps
// reach the Kabsch fit. Degenerate axes give the identity (refine_rotation then fails and
// the caller takes the polar decomposition).
Eigen::Quaterniond axis_frame(const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
  const double xx = x.squaredNorm();
  if (!(xx > 0)) return Eigen::Quaterniond::Identity();
  const Eigen::Vector3d ex = x / std::sqrt(xx);
  const Eigen::Vector3d yo = y - ex.dot(y) * ex;
  const double yy = yo.squaredNorm();
  if (!(yy > 1e-12 * xx)) return Eigen::Quaterniond::Identity();
  const Eigen::Vector3d ey = yo / std::sqrt(yy);
  Eigen::Matrix3d m;
  m.col(0) = ex;
  m.col(1) = ey;
  m.col(2) = ex.cross(ey);
  return Eigen::Quaterniond(m);
}
}  // namespace

bool ConstantChannels::any() const { return std::find(fixed.begin(), fixed.end(), 1) != fixed.end(); }

ConstantChannels find_constant_channels(const Motion& motion) {
  ConstantChannels c;
  const int channels = motion.channel_count();
  if (motion.frame_count == 0 || channels == 0) return c;
  c.fixed.assign(channels, 1);
  c.value.assign(motion.frame(0), motion.frame(0) + channels);
  for (int f = 1; f < motion.frame_count; ++f) {
    const double* v = motion.frame(f);
    for (int i = 0; i < channels; ++i)  // bitwise: -0 and 0 differ, as they do in the text
      if (c.fixed[i] && std::memcmp(&v[i], &c.value[i], sizeof(double)) != 0) c.fixed[i] = 0;
  }
  for (int i = 0; i < channels; ++i)
    if (!c.fixed[i]) c.value[i] = 0;
  if (!c.any()) c = {};
  return c;
}

int MarkerLayout::pivot_point(int bone) const {
  // ASF: a bone turns about its start (its parent's end unless it translates); BVH: the joint.
  if (skeleton_->format == SkeletonFormat::Bvh || bone == 0) return bone;
  return start_point_[bone] >= 0 ? start_point_[bone] : skeleton_->bones[bone].parent;
}

int MarkerLayout::rigid_bone() const {
  const Skeleton& s = *skeleton_;
  const int n = bone_count();
  auto constant = [&](int k) {
    for (std::size_t i = 0; i < s.bones[k].dofs.size(); ++i)
      if (!constants_.is_fixed(first_value_[k] + static_cast<int>(i))) return false;
    return true;
  };
  int rigid = 0;
  while (rigid < n && constant(rigid)) ++rigid;
  if (rigid == n || (rigid > 0 && s.format != SkeletonFormat::Bvh) || axis_marker_[rigid] < 0) return -1;
  int translations = 0, rotations = 0;  // a bit per axis
  for (const Channel c : s.bones[rigid].dofs) {
    if (is_length(c)) return -1;
    int& seen = is_rotation(c) ? rotations : translations;
    if (seen & (1 << channel_axis(c))) return -1;
    seen |= 1 << channel_axis(c);
  }
  if (translations != 7 || rotations != 7) return -1;
  for (std::size_t i = 0; i < s.bones[rigid].dofs.size(); ++i)
    if (constants_.is_fixed(first_value_[rigid] + static_cast<int>(i))) return -1;
  for (int k = rigid + 1; k < n; ++k) {  // bones outside its subtree: constant
    int a = k;
    while (a > rigid) a = s.bones[a].parent;
    if (a != rigid && !constant(k)) return -1;
  }
  return rigid;
}

int MarkerLayout::translation_marker(int bone) const {
  return bone == 0 || skeleton_->format == SkeletonFormat::Bvh ? bone : start_point_[bone];
}

MarkerLayout::MarkerLayout(std::shared_ptr<const Skeleton> skeleton, double offset_cm, const ConstantChannels* constants,
                           SolveRules rules)
    : skeleton_(std::move(skeleton)),
      offset_cm_(offset_cm),
      rules_(rules),
      solver_(*skeleton_, rules == SolveRules::Portable ? AngleMath::Portable : AngleMath::Libm) {
  const Skeleton& s = *skeleton_;
  const int n = static_cast<int>(s.bones.size());
  const bool asf = s.format == SkeletonFormat::Asf;
  if (constants && constants->any()) constants_ = *constants;
  first_value_ = s.channel_offsets();
  start_point_ = start_points(s);
  point_count_ = joint_point_count(s);
  vector_cm_.resize(n);
  responsible_.resize(n);
  axis_marker_.assign(n, -1);
  translates_.assign(n, 0);
  rotation_fixed_.assign(n, 0);
  some_rotation_fixed_.assign(n, 0);
  // Per bone, only while the targets are chosen: a translation channel (or ASF `l`) that
  // changes, an ASF `l` that changes, an ASF tx ty tz that changes.
  std::vector<char> variable_translation(n, 0), variable_length(n, 0), variable_start(n, 0);
  int next_marker = point_count_;
  const std::vector<BoneRest> rests = bone_rests(s);
  for (int k = 0; k < n; ++k) {
    const Bone& b = s.bones[k];
    vector_cm_[k] = rests[k].vector_cm;
    translates_[k] = (k == 0 || !asf) && has_translation(b);  // ASF below the root: start_point_
    int rotations = 0, fixed_rotations = 0;
    for (std::size_t i = 0; i < b.dofs.size(); ++i) {
      const bool fixed = constants_.is_fixed(first_value_[k] + static_cast<int>(i));
      if (is_rotation(b.dofs[i])) {
        ++rotations;
        fixed_rotations += fixed;
      } else if (!fixed) {
        variable_translation[k] = 1;
        (is_length(b.dofs[i]) ? variable_length : variable_start)[k] = 1;
      }
    }
    rotation_fixed_[k] = rotations > 0 && fixed_rotations == rotations;
    some_rotation_fixed_[k] = fixed_rotations > 0;
    const bool turns = k == 0 || has_rotation(b);
    // ASF: a bone has its own rotation (copied from the parent without dofs);
    // BVH: a joint's rotation is its own when it has rotation channels, else its parent's.
    responsible_[k] = turns ? k : responsible_[b.parent];
    if (turns) {
      rotating_.push_back(k);
      axis_marker_[k] = next_marker;
      next_marker += 2;
    }
  }
  const Pose rest = rest_pose(s, first_value_, constants_);
  // ASF: whether the end of bone b stays put relative to the start of r (its mover): no
  // changing `l` on the way, nor a changing translation below r.
  auto asf_rigid_end = [&](int b, int r) {
    for (int j = b; j != r; j = s.bones[j].parent)
      if (variable_translation[j]) return false;
    return !variable_length[r];
  };
  targets_.resize(n);
  for (int r : rotating_) {
    const Eigen::Vector3d pivot = rest.position[pivot_point(r)];
    std::vector<Target>& t = targets_[r];
    t.push_back({axis_marker_[r], Eigen::Vector3d(offset_cm_, 0, 0)});
    t.push_back({axis_marker_[r] + 1, Eigen::Vector3d(0, offset_cm_, 0)});
    // The points this rotation moves rigidly: ASF bones whose rotation is r's (r itself and
    // its children without rotation dofs) and the starts of translating bones whose parent
    // has r's rotation; BVH joints whose parent's rotation is r's. Not those with a changing
    // translation on the way from r (the point's own included).
    auto add = [&](int point, bool rigid) {
      const Eigen::Vector3d local = rest.position[point] - pivot;
      if (rigid && local.squaredNorm() > 1e-12) t.push_back({point, local});
    };
    for (int b = 1; b < n; ++b) {
      const int parent = s.bones[b].parent;
      if (!asf) {
        if (responsible_[parent] != r) continue;
        bool rigid = true;
        for (int j = b; j != r && j > 0; j = s.bones[j].parent) rigid = rigid && !variable_translation[j];
        add(b, rigid);
        continue;
      }
      if (responsible_[b] == r) add(b, asf_rigid_end(b, r));
      if (start_point_[b] >= 0 && responsible_[parent] == r) add(start_point_[b], !variable_start[b] && asf_rigid_end(parent, r));
    }
  }
}

std::vector<char> MarkerLayout::unread_markers() const {
  const Skeleton& s = *skeleton_;
  std::vector<char> unread(marker_count(), 1);
  for (int k = 0; k < bone_count(); ++k) {
    const Bone& b = s.bones[k];
    for (std::size_t i = 0; i < b.dofs.size(); ++i) {
      if (constants_.is_fixed(first_value_[k] + static_cast<int>(i))) continue;
      // Its own point solves its translation (ASF: its start) and its `l` (its end).
      if (is_translation(b.dofs[i]) && translates_[k]) unread[k] = 0;
      if (is_translation(b.dofs[i]) && start_point_[k] >= 0) unread[start_point_[k]] = 0;
      if (is_length(b.dofs[i])) unread[k] = 0;
    }
    if (axis_marker_[k] < 0 || rotation_fixed_[k]) continue;
    for (const Target& t : targets_[k]) unread[t.marker] = 0;  // a fitted rotation aims at these
  }
  return unread;
}

void MarkerLayout::markers_from_pose(const Pose& pose, Eigen::Vector3d* markers) const {
  for (int p = 0; p < point_count_; ++p) markers[p] = pose.position[p];
  for (int r : rotating_) {
    const Eigen::Vector3d& pivot = pose.position[pivot_point(r)];
    markers[axis_marker_[r]] = pivot + offset_cm_ * pose.rotation[r].col(0);
    markers[axis_marker_[r] + 1] = pivot + offset_cm_ * pose.rotation[r].col(1);
  }
}

namespace {
// SolveRules::Tracked: Newton from the last frame's rotation turned on by the last frame's
// turn (constant angular velocity: the first step is then small), else the polar factor.
Eigen::Matrix3d tracked_rotation(const Eigen::Matrix3d& h, int k, MarkerLayout::Tracker& t, bool tracking) {
  const Eigen::Quaterniond last = t.rotation[k];
  t.rotation[k] = last * t.turn[k];
  if (!(t.valid[k] && refine_rotation(h, t.rotation[k]))) {
    t.rotation[k] = Eigen::Quaterniond(nearest_rotation(h));
    t.turn[k] = Eigen::Quaterniond::Identity();
  } else {
    t.turn[k] = last.conjugate() * t.rotation[k];
  }
  t.valid[k] = tracking;
  return t.rotation[k].toRotationMatrix();
}

}  // namespace

Eigen::Matrix3d MarkerLayout::own_frame_rotation(const Eigen::Matrix3d& h, const Eigen::Vector3d& x,
                                                 const Eigen::Vector3d& y) {
  Eigen::Quaterniond q = axis_frame(x, y);
  if (!refine_rotation(h, q)) return nearest_rotation(h, AngleMath::Portable);
  return q.toRotationMatrix();
}

void MarkerLayout::channels_from_markers(const Eigen::Vector3d* markers, double* frame, const double* hint,
                                         Tracker* tracker) const {
  const Skeleton& s = *skeleton_;
  const int n = bone_count();
  const bool asf = s.format == SkeletonFormat::Asf;
  Tracker local;
  Tracker& t = tracker ? *tracker : local;
  if (static_cast<int>(t.valid.size()) != n) {
    t.rotation.assign(n, Eigen::Quaterniond::Identity());
    t.turn.assign(n, Eigen::Quaterniond::Identity());
    t.valid.assign(n, 0);
    t.world.resize(n);
    t.point.resize(point_count_);
  }
  std::vector<Eigen::Matrix3d>& rotation = t.world;
  std::vector<Eigen::Vector3d>& point = t.point;
  for (std::size_t c = 0; c < constants_.fixed.size(); ++c)
    if (constants_.fixed[c]) frame[c] = constants_.value[c];
  const std::uint8_t* fixed = constants_.fixed.empty() ? nullptr : constants_.fixed.data();
  for (int k = 0; k < n; ++k) {
    const Bone& b = s.bones[k];
    const Eigen::Matrix3d parent = b.parent < 0 ? Eigen::Matrix3d::Identity() : rotation[b.parent];
    if (k == 0 || translates_[k]) {
      // The joint's own decoded point, through its translation channels (a root without
      // any stays at its rest point).
      point[k] = solver_.solve_translation(k, parent, k == 0 ? Eigen::Vector3d::Zero() : point[b.parent], markers[k],
                                           frame, fixed);
    } else if (!asf) {
      point[k] = point[b.parent] + parent * vector_cm_[k];  // a BVH joint sits before it turns
    } else if (start_point_[k] >= 0) {
      point[start_point_[k]] = solver_.solve_translation(k, parent, point[b.parent], markers[start_point_[k]], frame, fixed);
    }
    if (rotation_fixed_[k]) {
      rotation[k] = solver_.realised_rotation(k, parent, frame);
    } else if (axis_marker_[k] >= 0) {
      // Kabsch about the realised pivot: R maximising Σ (R·local)·(target − pivot).
      const Eigen::Vector3d& pivot = point[pivot_point(k)];
      Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
      for (const Target& target : targets_[k]) h += (markers[target.marker] - pivot) * target.local.transpose();
      // The implied z marker (x × y, rotations keep cross products): keeps h full rank when
      // a bone's points all lie in its xy plane, so the fast iterations apply.
      const Eigen::Vector3d z = (markers[axis_marker_[k]] - pivot).cross(markers[axis_marker_[k] + 1] - pivot) / offset_cm_;
      h.col(2) += (0.05 * offset_cm_) * z;  // light: the points lead
      const Eigen::Matrix3d wanted = rules_ == SolveRules::Portable
                                         ? own_frame_rotation(h, markers[axis_marker_[k]] - pivot,
                                                              markers[axis_marker_[k] + 1] - pivot)
                                         : tracked_rotation(h, k, t, tracker != nullptr);
      // Constant channels keep their stored values; the others are solved around them.
      // Portable rules solve without the hint: the decoder makes the angles continuous.
      rotation[k] = solver_.solve_bone_rotation(k, parent, wanted, frame, rules_ == SolveRules::Portable ? nullptr : hint,
                                                some_rotation_fixed_[k] ? fixed : nullptr);
    } else {
      rotation[k] = parent;
    }
    if (asf && k != 0) point[k] = solver_.solve_length(k, rotation[k], point[pivot_point(k)], markers[k], frame, fixed);
  }
}

}  // namespace mocapz::codec
