// World pose → channel values: the inverse of forward kinematics for one skeleton. Each
// bone's local rotation is taken against its parent's *realised* rotation (after the
// parent's own dof projection), so a projection error is not passed down the chain.
// Used by format conversion and by the codec's decoder (markers → bone rotations → AMC/BVH).
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mocap/fk.hpp"
#include "mocap/rotation.hpp"
#include "mocap/skeleton.hpp"

namespace mocapz {

class ChannelSolver {
 public:
  // `math`: the trigonometry of its Euler conversions (rotation.hpp).
  explicit ChannelSolver(const Skeleton& skeleton, AngleMath math = AngleMath::Libm);

  // target.rotation: the wanted world rotation of every bone (ASF G_k, BVH W_j).
  // target.position: the wanted world point of every bone (cm); used for the root's and any
  // other bone's translation channels. `hint` (the previous frame's values, or null) keeps
  // Euler angles continuous. Writes skeleton.channel_count() values to `frame`.
  void solve(const Pose& target, double* frame, const double* hint = nullptr) const;

  // One bone only: the rotation channels of `bone` whose world rotation, under a parent at
  // `parent_world`, comes closest to `wanted_world`. Returns the realised world rotation.
  // Channels flagged in `fixed` (per value of the frame, or null) keep the value in `frame`
  // and the others are solved around them (exact whenever `wanted_world` is reachable so).
  Eigen::Matrix3d solve_bone_rotation(int bone, const Eigen::Matrix3d& parent_world,
                                      const Eigen::Matrix3d& wanted_world, double* frame,
                                      const double* hint = nullptr, const std::uint8_t* fixed = nullptr) const;

  // The translation channels of `bone` (the root, a BVH joint with position channels, an ASF
  // bone with tx ty tz) that put its point (ASF below the root: its start) at `wanted_cm`
  // under a parent at `parent_world` / `parent_point` (the root: identity / origin; ASF: the
  // parent's end); axes without a channel keep their rest value. Returns the realised point,
  // cm, exactly as ForwardKinematics computes it. Channels flagged in `fixed` (per value of
  // the frame, or null) keep the value already in `frame`.
  Eigen::Vector3d solve_translation(int bone, const Eigen::Matrix3d& parent_world, const Eigen::Vector3d& parent_point,
                                    const Eigen::Vector3d& wanted_cm, double* frame,
                                    const std::uint8_t* fixed = nullptr) const;
  // ASF `l`: the length change that puts the end of `bone` (world rotation `world`, start at
  // `start`) nearest to `wanted_cm`, unless flagged in `fixed`. Returns the realised end, cm,
  // exactly as ForwardKinematics computes it (a bone without `l`: its rest length).
  Eigen::Vector3d solve_length(int bone, const Eigen::Matrix3d& world, const Eigen::Vector3d& start,
                               const Eigen::Vector3d& wanted_cm, double* frame, const std::uint8_t* fixed = nullptr) const;
  Eigen::Vector3d solve_root_translation(const Eigen::Vector3d& wanted_cm, double* frame) const {
    return solve_translation(0, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), wanted_cm, frame);
  }
  // The world rotation `bone`'s rotation channels in `frame` give under `parent_world`.
  Eigen::Matrix3d realised_rotation(int bone, const Eigen::Matrix3d& parent_world, const double* frame) const;

  // A run of `count` frames solved without a hint at its first frame, made continuous with
  // `previous` (the frame before the run): each bone's rotation angles get the branch and
  // whole turns that bring the run's first frame nearest to `previous`, every frame alike.
  void continue_angles(const double* previous, double* run, int count) const;

  // Per bone (per_bone[bone_count]): the branch and whole turns that bring its rotation angles
  // in `frame` nearest to `reference` (the frame before, or the original motion's); channels
  // flagged in `fixed` (or null) are left as they are, and a bone with one never flips.
  void nearest_branches(const double* reference, const double* frame, const std::uint8_t* fixed,
                        EulerContinuation* per_bone) const;
  // Frames 1..count−1 of `frames` each made continuous with the one before (as nearest_branches
  // then apply_branches, frame after frame, but bone by bone: the bones are independent).
  void make_continuous(double* frames, int count, const std::uint8_t* fixed) const;
  // Applies per_bone's branches to `count` consecutive frames.
  void apply_branches(const EulerContinuation* per_bone, double* frames, int count) const;
  int bone_count() const { return static_cast<int>(bones_.size()); }

 // What solving a bone needs (the lane decoder, codec/markers.hpp, repeats these steps).
  struct BoneSolve : BoneRest {
    std::vector<int> rotation_slots;  // dof indices of rotations, in matrix order
    std::vector<int> matrix_axes;     // their axes, in matrix order
    bool asf_start = false;           // ASF below the root: translations move its start, in C
    int length_slot = -1;             // dof index of ASF `l`, or -1
  };
  const BoneSolve& bone(int k) const { return bones_[k]; }
  double cm_per_unit() const { return cm_per_unit_; }

 private:
  AngleMath math_;
  SkeletonFormat format_;
  int channel_count_;
  double cm_per_unit_;
  std::vector<BoneSolve> bones_;
  std::vector<double> rotation_weight_;  // per channel: 1 if a bone's rotation (make_continuous), else 0
};

}  // namespace mocapz
