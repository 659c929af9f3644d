#include "mocap/fk.hpp"

#include <cmath>

#include "mocap/portable_trig.hpp"
#include "mocap/rotation.hpp"

namespace mocapz {

namespace {
// Rotation, translation (cm) and length change (`l`, file units) from one bone's channel
// values. ASF applies rotations in the listed order about fixed axes (R = R_last·…·R_first);
// BVH about current axes.
void apply_channels(bool fixed_axes, const std::vector<Channel>& dofs, const double* values,
                    double cm_per_unit, Eigen::Matrix3d& rotation, Eigen::Vector3d& translation, double& stretch) {
  rotation.setIdentity();
  translation.setZero();
  stretch = 0;
  for (std::size_t i = 0; i < dofs.size(); ++i) {
    const Channel c = dofs[i];
    if (is_length(c)) {
      stretch = values[i];
      continue;
    }
    if (is_translation(c)) {
      translation[channel_axis(c)] += values[i] * cm_per_unit;
      continue;
    }
    // One axis rotation touches two rows (fixed axes: R·M) or two columns (current axes:
    // M·R): 12 multiplications instead of a full 3×3 product.
    const int a = channel_axis(c), j = (a + 1) % 3, k = (a + 2) % 3;
    double sn = 0, cs = 1;
    portable::sincos_degrees(values[i], sn, cs);
    if (fixed_axes) {
      const Eigen::RowVector3d rj = rotation.row(j), rk = rotation.row(k);
      rotation.row(j) = cs * rj - sn * rk;
      rotation.row(k) = sn * rj + cs * rk;
    } else {
      const Eigen::Vector3d cj = rotation.col(j), ck = rotation.col(k);
      rotation.col(j) = cs * cj + sn * ck;
      rotation.col(k) = -sn * cj + cs * ck;
    }
  }
}
}  // namespace

bool has_translation(const Bone& bone) {
  for (Channel c : bone.dofs)
    if (is_translation(c)) return true;
  return false;
}

bool has_length(const Bone& bone) {
  for (Channel c : bone.dofs)
    if (is_length(c)) return true;
  return false;
}

std::vector<int> start_points(const Skeleton& s) {
  std::vector<int> start(s.bones.size(), -1);
  int next = static_cast<int>(s.bones.size());
  for (std::size_t k = 1; s.format == SkeletonFormat::Asf && k < s.bones.size(); ++k)
    if (has_translation(s.bones[k])) start[k] = next++;
  return start;
}

int joint_point_count(const Skeleton& s) {
  const std::vector<int> start = start_points(s);
  int n = static_cast<int>(s.bones.size());
  for (int p : start) n += p >= 0;
  return n;
}

std::string joint_point_name(const Skeleton& s, int point) {
  if (point < static_cast<int>(s.bones.size())) return s.bones[point].name;
  const std::vector<int> start = start_points(s);
  for (std::size_t k = 0; k < start.size(); ++k)
    if (start[k] == point) return s.bones[k].name + " start";
  return "point " + std::to_string(point);
}

std::vector<int> joint_point_parents(const Skeleton& s) {
  const std::vector<int> start = start_points(s);
  std::vector<int> parent(joint_point_count(s), -1);
  for (std::size_t k = 0; k < s.bones.size(); ++k) {
    parent[k] = start[k] >= 0 ? start[k] : s.bones[k].parent;
    if (start[k] >= 0) parent[start[k]] = s.bones[k].parent;
  }
  return parent;
}

namespace {

BoneRest bone_rest(const Skeleton& skeleton, int k) {
  const Bone& b = skeleton.bones[k];
  BoneRest r;
  r.parent = b.parent;
  r.dofs = b.dofs;
  if (skeleton.format == SkeletonFormat::Asf) {
    const std::vector<int> axes = asf_axis_order_to_matrix_axes(b.axis_order);
    // axis_deg is (ax, ay, az); the order string says which is applied first.
    double angles[3];
    for (int q = 0; q < 3; ++q) angles[q] = b.axis_deg[axes[q]];
    r.pre = euler_to_matrix(axes, angles);
    r.post = r.pre.transpose();
    r.vector_cm = b.direction * (b.length * skeleton.cm_per_unit);
    r.length_dir_cm = b.direction * skeleton.cm_per_unit;
    if (k == 0) r.base_cm = skeleton.root_position * skeleton.cm_per_unit;
  } else {
    r.pre = r.post = Eigen::Matrix3d::Identity();
    r.vector_cm = b.offset * skeleton.cm_per_unit;
    r.base_cm = r.vector_cm;
    for (Channel c : b.dofs)
      if (is_translation(c)) r.base_cm[channel_axis(c)] = 0;
  }
  return r;
}

}  // namespace

std::vector<BoneRest> bone_rests(const Skeleton& skeleton) {
  const std::vector<int> offsets = skeleton.channel_offsets();
  const std::vector<int> start = start_points(skeleton);
  std::vector<BoneRest> rests;
  rests.reserve(skeleton.bones.size());
  for (std::size_t k = 0; k < skeleton.bones.size(); ++k) {
    rests.push_back(bone_rest(skeleton, static_cast<int>(k)));
    rests.back().first_value = offsets[k];
    rests.back().start_point = start[k];
  }
  return rests;
}

ForwardKinematics::ForwardKinematics(const Skeleton& skeleton)
    : format_(skeleton.format),
      cm_per_unit_(skeleton.cm_per_unit) {
  point_count_ = joint_point_count(skeleton);
  std::vector<BoneRest> rests = bone_rests(skeleton);
  bones_.reserve(rests.size());
  for (std::size_t k = 0; k < rests.size(); ++k) {
    BoneFk fk;
    static_cast<BoneRest&>(fk) = std::move(rests[k]);
    fk.translates_start = fk.start_point >= 0;
    fk.stretches = skeleton.format == SkeletonFormat::Asf && has_length(skeleton.bones[k]);
    bones_.push_back(std::move(fk));
  }
}

void ForwardKinematics::local(int bone, const double* frame, Local& out) const {
  const BoneFk& b = bones_[static_cast<std::size_t>(bone)];
  apply_channels(format_ == SkeletonFormat::Asf, b.dofs, frame + b.first_value, cm_per_unit_, out.rotation,
                 out.translation, out.stretch);
}

void ForwardKinematics::place(int bone, const Local& local, Pose& pose) const {
  const std::size_t k = static_cast<std::size_t>(bone);
  const BoneFk& b = bones_[k];
  const Eigen::Matrix3d parent_rotation = b.parent < 0 ? Eigen::Matrix3d::Identity() : pose.rotation[b.parent];
  const Eigen::Vector3d parent_position = b.parent < 0 ? Eigen::Vector3d::Zero() : pose.position[b.parent];
  if (format_ == SkeletonFormat::Asf) {
    pose.rotation[k] = parent_rotation * b.pre * local.rotation * b.post;
    if (b.parent < 0) {
      pose.position[k] = b.base_cm + local.translation;
      return;
    }
    Eigen::Vector3d start = parent_position;
    if (b.translates_start)
      pose.position[b.start_point] = start = parent_position + parent_rotation * (b.pre * local.translation);
    pose.position[k] = b.stretches ? Eigen::Vector3d(start + pose.rotation[k] * (b.vector_cm + local.stretch * b.length_dir_cm))
                                   : Eigen::Vector3d(start + pose.rotation[k] * b.vector_cm);
  } else {
    pose.rotation[k] = parent_rotation * local.rotation;
    pose.position[k] = parent_position + parent_rotation * (b.base_cm + local.translation);
  }
}

void ForwardKinematics::compute(const double* frame, Pose& pose) const {
  resize(pose);
  Local local_transform;
  for (int k = 0; k < bone_count(); ++k) {
    local(k, frame, local_transform);
    place(k, local_transform, pose);
  }
}

void ForwardKinematics::resize(Pose& pose) const {
  pose.rotation.resize(bones_.size());
  pose.position.resize(static_cast<std::size_t>(point_count_));
}

std::vector<double> rest_frame(const Skeleton& s) {
  std::vector<double> frame;
  frame.reserve(s.channel_count());
  for (const Bone& b : s.bones)
    for (Channel c : b.dofs)
      frame.push_back(s.format == SkeletonFormat::Bvh && is_translation(c) ? b.offset[channel_axis(c)] : 0.0);
  return frame;
}

std::vector<Eigen::Vector3d> joint_positions(const Motion& motion) {
  ForwardKinematics fk(*motion.skeleton);
  const int n = fk.point_count();
  std::vector<Eigen::Vector3d> out(std::size_t(motion.frame_count) * n);
  Pose pose;
  for (int f = 0; f < motion.frame_count; ++f) {
    fk.compute(motion.frame(f), pose);
    for (int k = 0; k < n; ++k) out[std::size_t(f) * n + k] = pose.position[k];
  }
  return out;
}

}  // namespace mocapz
