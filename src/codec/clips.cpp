#include "codec/clips.hpp"

#include <cmath>
#include <numbers>

#include "mocap/fk.hpp"

namespace mocapz::codec {

int clip_count(int frames, int clip_frames) {
  if (frames <= 1) return 1;
  return (frames - 1 + clip_frames - 2) / (clip_frames - 1);
}

std::vector<Eigen::Vector3d> motion_markers(const Motion& motion, const MarkerLayout& layout) {
  const int m = layout.marker_count();
  std::vector<Eigen::Vector3d> out(std::size_t(motion.frame_count) * m);
  const ForwardKinematics fk(*motion.skeleton);
  FramePoses poses(fk, motion.values.data(), motion.frame_count, motion.channel_count(), false);
  for (int f = 0; f < motion.frame_count; ++f) layout.markers_from_pose(poses.at(f).pose, out.data() + std::size_t(f) * m);
  return out;
}

Eigen::Matrix3d yaw_rotation(double yaw_deg) {
  const double r = yaw_deg * std::numbers::pi / 180.0;
  Eigen::Matrix3d m;
  m << std::cos(r), 0, std::sin(r), 0, 1, 0, -std::sin(r), 0, std::cos(r);
  return m;
}

ClipAnchor anchor_of(const Eigen::Vector3d& root_position, const Eigen::Matrix3d& root_rotation) {
  const Eigen::Vector3d forward = root_rotation.col(2);
  // atan2 of the ground-plane part: defined (if arbitrary) even when the body points up.
  return {root_position.x(), root_position.z(), std::atan2(forward.x(), forward.z()) * 180.0 / std::numbers::pi};
}

Eigen::Vector3d to_anchor(const ClipAnchor& a, const Eigen::Vector3d& world) {
  return yaw_rotation(a.yaw_deg).transpose() * (world - Eigen::Vector3d(a.x_cm, 0, a.z_cm));
}

Eigen::Vector3d from_anchor(const ClipAnchor& a, const Eigen::Vector3d& local) {
  return yaw_rotation(a.yaw_deg) * local + Eigen::Vector3d(a.x_cm, 0, a.z_cm);
}

Eigen::MatrixXd clip_samples(const Eigen::Vector3d* world_markers, int marker_count, int frames, int clip_frames,
                             const ClipAnchor& anchor) {
  Eigen::MatrixXd samples(clip_frames, 3 * marker_count);
  const Eigen::Matrix3d unturn = yaw_rotation(anchor.yaw_deg).transpose();
  const Eigen::Vector3d origin(anchor.x_cm, 0, anchor.z_cm);
  for (int i = 0; i < clip_frames; ++i) {
    const int f = std::min(i, frames - 1);  // padding repeats the last frame
    const Eigen::Vector3d* row = world_markers + std::size_t(f) * marker_count;
    for (int m = 0; m < marker_count; ++m) samples.block<1, 3>(i, 3 * m) = (unturn * (row[m] - origin)).transpose();
  }
  return samples;
}

}  // namespace mocapz::codec
