// Forward kinematics: joint positions in centimetres and world rotations per bone.
//  ASF (CMU convention, docs/METHOD.md §3.2): G_k = G_parent · C_k · M_k · C_k⁻¹ with C_k the
//    bone's `axis` and M_k its dof values (missing dof = 0); the bone's end is
//    start + (length_k + l_k) · G_k · direction_k, its start the parent's end, moved by
//    G_parent · C_k · (tx, ty, tz) when the bone has translation dofs (t in the bone's axis
//    frame, before its own rotation, as Acclaim's L = C⁻¹·M·C·B has it). Root: G = C·M·C⁻¹,
//    position = `position` + translation. A bone's point is its end; a bone below the root
//    with translation dofs has its start as a second point (docs/CODEC.md).
//  BVH: W_j = W_parent · R_j (channels in the listed order about current axes),
//    p_j = p_parent + W_parent · v_j, where v_j is the joint's OFFSET with each axis that has
//    a position channel replaced by that channel's value (the OFFSET is then only the rest
//    pose: Mixamo/MotionBuilder files put 6 channels on every joint). A joint's point is its
//    position; End Sites are points too.
//  Sines and cosines from mocap/portable_trig.hpp, not libm: the encoder builds its clips,
//  measures errors and places fix-ups with this FK, so its numbers (and the archive's bytes)
//  do not depend on the machine's libm.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "mocap/lanes.hpp"
#include "mocap/skeleton.hpp"

namespace mocapz {

// The joint points of a skeleton: every bone's point (bone order), then the start of every
// ASF bone below the root that has translation dofs (bone order). Errors are measured on all.
int joint_point_count(const Skeleton& skeleton);
std::vector<int> start_points(const Skeleton& skeleton);  // per bone: its start point, or -1
std::string joint_point_name(const Skeleton& skeleton, int point);  // "lhumerus", "lhumerus start"
// Per joint point, the point a bone line is drawn to (-1 for the root): a bone's point hangs
// from its start point when it has one, else from its parent bone's point.
std::vector<int> joint_point_parents(const Skeleton& skeleton);

struct Pose {
  std::vector<Eigen::Matrix3d> rotation;  // per bone: world rotation (ASF G_k, BVH W_j)
  std::vector<Eigen::Vector3d> position;  // per joint point (joint_point_count): world, cm
};

// What is fixed about a bone's frame: ASF C_k (`pre`) and C_k⁻¹ (`post`), BVH identity; the
// vector from its origin to its point at rest, cm (ASF length·direction, BVH offset); and
// `base_cm`, what its translation channels t (cm, axis by axis) are added to: the BVH offset
// with every axis that has a channel zeroed (the point is p_parent + W_parent·(base + t)),
// the ASF root's `position` (its point is position + t), zero for other ASF bones (their
// start is the parent's end + G_parent·C·t). `length_dir_cm`: ASF, the bone's direction in
// cm per file unit, what its `l` scales.
struct BoneRest {
  Eigen::Matrix3d pre, post;
  Eigen::Vector3d vector_cm;
  Eigen::Vector3d base_cm = Eigen::Vector3d::Zero();
  Eigen::Vector3d length_dir_cm = Eigen::Vector3d::Zero();
  int parent = -1;
  int first_value = 0;       // its first channel in a frame
  std::vector<Channel> dofs;
  int start_point = -1;      // its start's index in Pose::position, or -1
};
// Every bone's, in skeleton order.
std::vector<BoneRest> bone_rests(const Skeleton& skeleton);

class ForwardKinematics {
 public:
  explicit ForwardKinematics(const Skeleton& skeleton);

  // `frame` holds skeleton.channel_count() values in model order.
  void compute(const double* frame, Pose& pose) const;
  // The two halves of a bone's step, for callers that change one bone's channels at a time
  // (the encoder's fix-ups, docs/PIPELINE.md): what its own channels give (rotation about its
  // axes, translation cm, `l`), and the bone placed under its parent from that (`pose` holds
  // the parent already, and is resize()d). compute is exactly local + place per bone.
  struct Local {
    Eigen::Matrix3d rotation;
    Eigen::Vector3d translation;
    double stretch = 0;
  };
  void local(int bone, const double* frame, Local& out) const;
  void place(int bone, const Local& local, Pose& pose) const;
  void resize(Pose& pose) const;
  // A frame's pose and, when asked for, the Local of every bone it was placed from.
  struct Placed {
    Pose pose;
    std::vector<Local> locals;  // per bone, or empty
  };
  // compute() for kLanes frames at once, a frame per lane of a vector register
  // (src/mocap/fk_lanes.cpp): out[l] gets exactly the bits compute(frames[l]) gives (and
  // local()'s, with `with_locals`). Repeat a pointer to fill the lanes of a short batch.
  void compute_lanes(const double* const* frames, Placed* out, bool with_locals) const;
  int bone_count() const { return static_cast<int>(bones_.size()); }
  int point_count() const { return point_count_; }

 private:
  struct BoneFk : BoneRest {
    bool translates_start = false;  // ASF below the root: has tx ty tz
    bool stretches = false;         // ASF: has `l`
  };
  void compute_lanes_body(const double* const* frames, Placed* out, bool with_locals) const;
  void compute_lanes_sse2(const double* const* frames, Placed* out, bool with_locals) const;
  void compute_lanes_avx2(const double* const* frames, Placed* out, bool with_locals) const;
  void compute_lanes_avx512(const double* const* frames, Placed* out, bool with_locals) const;
  SkeletonFormat format_;
  double cm_per_unit_;
  int point_count_ = 0;
  std::vector<BoneFk> bones_;
};

// The poses of a motion's frames asked for in increasing order, computed kLanes frames at a
// time by compute_lanes (the encoder reads every frame's FK once: markers, errors, fix-ups).
class FramePoses {
 public:
  // `values`: frame_count × the skeleton's channels, alive while this is.
  FramePoses(const ForwardKinematics& fk, const double* values, int frame_count, int channels, bool with_locals);
  const ForwardKinematics::Placed& at(int frame);

 private:
  const ForwardKinematics& fk_;
  const double* values_;
  int frame_count_, channels_;
  bool with_locals_;
  int first_ = -1;  // the batch's first frame
  ForwardKinematics::Placed batch_[kLanes];
};

bool has_translation(const Bone& bone);  // tx ty tz (Xposition ...)
bool has_length(const Bone& bone);       // ASF `l`

// The channel values of the rest pose: rotations 0, BVH position channels at the joint's
// OFFSET (where it sits at rest), ASF translations 0.
std::vector<double> rest_frame(const Skeleton& skeleton);

// Every joint point for every frame: frame_count × joint_point_count positions, cm.
std::vector<Eigen::Vector3d> joint_positions(const Motion& motion);

}  // namespace mocapz
