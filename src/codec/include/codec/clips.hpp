// Cutting motions into clips (docs/METHOD.md §4.2). Clip c covers frames [c·(L−1), c·(L−1)+L−1]:
// consecutive clips share their boundary frame, so decoding is seamless. A motion whose
// length is not 1 + a multiple of L−1 gets a last clip padded by repeating its last frame
// (every clip vector has the same size, which K-means and PCA need); the decoder drops the
// padding. Each clip is expressed relative to its anchor: the root's ground position (x, z)
// and heading (yaw about +y, the up axis of CMU data) at its first frame, so the same movement
// done elsewhere or facing elsewhere looks the same.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "codec/markers.hpp"
#include "mocap/skeleton.hpp"

namespace mocapz::codec {

struct ClipAnchor {
  double x_cm = 0, z_cm = 0;  // root position on the ground plane
  double yaw_deg = 0;         // heading about +y
};

// Number of clips for `frames` frames (>= 1) with clips of `clip_frames` (>= 2).
int clip_count(int frames, int clip_frames);
inline int clip_first_frame(int clip, int clip_frames) { return clip * (clip_frames - 1); }

// World markers of every frame: frame_count × layout.marker_count() points, cm.
std::vector<Eigen::Vector3d> motion_markers(const Motion& motion, const MarkerLayout& layout);

// The anchor of a pose: root (x, z) and the heading of the root's +z axis on the ground.
ClipAnchor anchor_of(const Eigen::Vector3d& root_position, const Eigen::Matrix3d& root_rotation);

// World → anchor frame: Ry(−yaw)·(p − (x, 0, z)); and back.
Eigen::Vector3d to_anchor(const ClipAnchor& a, const Eigen::Vector3d& world);
Eigen::Vector3d from_anchor(const ClipAnchor& a, const Eigen::Vector3d& local);
Eigen::Matrix3d yaw_rotation(double yaw_deg);

// A clip's samples relative to `anchor`: clip_frames × (3·markers), from the world markers of
// its frames (`frames` rows of marker_count points, the clip's first frame first; past them
// the last row repeats: the padding at a motion's end).
Eigen::MatrixXd clip_samples(const Eigen::Vector3d* world_markers, int marker_count, int frames, int clip_frames,
                             const ClipAnchor& anchor);

}  // namespace mocapz::codec
