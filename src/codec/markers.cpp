#include "codec/markers.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <map>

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
}  // namespace

MarkerLayout::MarkerLayout(std::shared_ptr<const Skeleton> canonical, double offset_cm)
    : canonical_(std::move(canonical)), offset_cm_(offset_cm) {
  const Skeleton& s = *canonical_;
  const int n = static_cast<int>(s.bones.size());
  const bool asf = s.format == SkeletonFormat::Asf;
  bone_vector_cm_.resize(n);
  frame_bone_.resize(n);
  for (int k = 0; k < n; ++k) {
    const Bone& b = s.bones[k];
    bone_vector_cm_[k] = (asf ? Eigen::Vector3d(b.direction * b.length) : b.offset) * s.cm_per_unit;
    const bool rotates = k == 0 || has_rotation(b);  // the root always carries the position
    frame_bone_[k] = rotates ? k : frame_bone_[b.parent];
    if (rotates) rotating_.push_back(k);
  }
  // A bone's origin is the point it turns about: ASF the parent's end (the root: its
  // position), BVH the joint itself. Siblings share an origin: store it once.
  std::map<int, int> marker_of_point;
  origin_marker_.assign(n, -1);
  for (int r : rotating_) {
    const int point = asf && r != 0 ? s.bones[r].parent : r;
    auto [it, fresh] = marker_of_point.emplace(point, marker_count());
    if (fresh) marker_source_.push_back({r, -1});
    origin_marker_[r] = it->second;
    marker_source_.push_back({r, 0});
    marker_source_.push_back({r, 1});
  }
}

void MarkerLayout::markers_from_pose(const Pose& pose, Eigen::Vector3d* markers) const {
  const Skeleton& s = *canonical_;
  const int n = bone_count();
  const bool asf = s.format == SkeletonFormat::Asf;
  // Points of the canonical skeleton in this pose.
  Eigen::Vector3d points[256];
  std::vector<Eigen::Vector3d> heap;
  Eigen::Vector3d* point = points;
  if (n > 256) {
    heap.resize(n);
    point = heap.data();
  }
  for (int k = 0; k < n; ++k) {
    const int p = s.bones[k].parent;
    if (p < 0) {
      point[k] = pose.position[0];
    } else {
      const Eigen::Matrix3d& turn = asf ? pose.rotation[frame_bone_[k]] : pose.rotation[frame_bone_[p]];
      point[k] = point[p] + turn * bone_vector_cm_[k];
    }
  }
  for (std::size_t m = 0; m < marker_source_.size(); ++m) {
    const MarkerSource& src = marker_source_[m];
    const int b = src.bone;
    const Eigen::Vector3d origin = asf && b != 0 ? point[s.bones[b].parent] : point[b];
    markers[m] = src.axis < 0 ? origin : Eigen::Vector3d(origin + offset_cm_ * pose.rotation[b].col(src.axis));
  }
}

void MarkerLayout::pose_from_markers(const Eigen::Vector3d* markers, Pose& pose) const {
  const int n = bone_count();
  pose.rotation.resize(n);
  pose.position.assign(n, Eigen::Vector3d::Zero());
  // Kabsch: the rotation taking the bone's local points {0, s·x, s·y} onto the markers.
  const Eigen::Vector3d local_centroid = Eigen::Vector3d(offset_cm_, offset_cm_, 0) / 3.0;
  const Eigen::Vector3d local[3] = {-local_centroid, Eigen::Vector3d(offset_cm_, 0, 0) - local_centroid,
                                    Eigen::Vector3d(0, offset_cm_, 0) - local_centroid};
  std::size_t m = 0;
  for (int r : rotating_) {
    while (marker_source_[m].bone != r || marker_source_[m].axis != 0) ++m;
    const Eigen::Vector3d q[3] = {markers[origin_marker_[r]], markers[m], markers[m + 1]};
    const Eigen::Vector3d centroid = (q[0] + q[1] + q[2]) / 3.0;
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i) h += local[i] * (q[i] - centroid).transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d correction = Eigen::Matrix3d::Identity();
    correction(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
    pose.rotation[r] = svd.matrixV() * correction * svd.matrixU().transpose();
  }
  for (int k = 0; k < n; ++k) pose.rotation[k] = pose.rotation[frame_bone_[k]];
  pose.position[0] = markers[origin_marker_[0]];
}

}  // namespace mocapz::codec
