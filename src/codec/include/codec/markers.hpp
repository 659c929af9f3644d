// Virtual markers (Arikan's "flags", docs/METHOD.md §4.1): the point of every bone (ASF: its end,
// the root: its position; BVH: the joint, End Sites too) plus, for every bone that turns,
// two points `offset_cm` along its local x and y axes from its pivot. Positions are linear,
// so PCA on them is meaningful and their errors are centimetres.
//
// Markers are placed on the subject's own skeleton (measured choice, docs/CODEC.md): the
// decoder can then fit each bone's rotation to the decoded joint positions themselves,
// bone by bone from the root about its *realised* pivot, so a position error does not add
// up along a chain (a hand is as accurate as the hand marker, not the sum of the arm's
// rotation errors). Clips of different subjects still share clusters: one topology, one
// codebook; bone-length differences are a few principal components.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mocap/channel_solver.hpp"
#include "mocap/fk.hpp"
#include "mocap/lane_math.hpp"
#include "mocap/skeleton.hpp"

namespace mocapz::codec {

// Channels whose value never changes over a motion (bitwise): stored once per motion, set
// exactly by the decoder and never solved or fixed (docs/CODEC.md). Files with position
// channels on every joint hold constant translations on all joints but one or two.
struct ConstantChannels {
  std::vector<std::uint8_t> fixed;  // per channel of the skeleton: 1 = constant (empty: none)
  std::vector<double> value;        // per channel: its value where fixed, else 0
  bool is_fixed(int channel) const { return !fixed.empty() && fixed[channel]; }
  bool any() const;
};
// The constant channels of a motion (every channel, when it has fewer than two frames).
ConstantChannels find_constant_channels(const Motion& motion);

// Skeletons with the same bones, parents and dof lists share a topology (all CMU ASF
// subjects do); the key names it.
std::string topology_key(const Skeleton& skeleton);

// How channels_from_markers turns markers into channels: part of what an archive's
// format_version fixes, since the encoder's fix-ups are computed against these numbers
// (docs/FORMAT.md).
enum class SolveRules {
  // Formats 1–2: each bone's rotation refined from the last frame's (a Tracker carries it),
  // libm trigonometry.
  Tracked,
  // Format 3: every frame on its own — each bone's rotation refined from the frame made by
  // its own two axis markers —, portable trigonometry (the same bits on every machine),
  // Euler angles canonical (the decoder makes them continuous afterwards).
  Portable,
};

class MarkerLayout {
 public:
  // `constants` (the motion's, or null: none) only changes how markers are decoded; the
  // markers themselves are the same for every motion of the topology.
  MarkerLayout(std::shared_ptr<const Skeleton> skeleton, double offset_cm, const ConstantChannels* constants = nullptr,
               SolveRules rules = SolveRules::Portable);
  SolveRules rules() const { return rules_; }

  int marker_count() const { return point_count_ + 2 * static_cast<int>(rotating_.size()); }
  int bone_count() const { return static_cast<int>(skeleton_->bones.size()); }
  int point_count() const { return point_count_; }  // joint points (fk.hpp): the first markers
  double offset_cm() const { return offset_cm_; }
  const ChannelSolver& solver() const { return solver_; }
  const Skeleton& skeleton() const { return *skeleton_; }

  // Per marker: 1 when channels_from_markers never reads it, given the constants (the point of
  // a bone whose position channels are all constant and that no fitted rotation aims at, the
  // axis markers of a bone whose rotation is constant). The encoder fills those of a dummy
  // root (bones above the clip anchor) with the anchor bone's, so a root left at the origin
  // does not move in every clip and cost principal components (docs/CODEC.md).
  std::vector<char> unread_markers() const;
  int axis_marker(int bone) const { return axis_marker_[bone]; }  // its x marker (y is next), or -1
  // The bone whose channels alone take a rigid move of the whole pose (a clip's anchor), or −1:
  // the first bone with a channel that changes, when it has three translation and three
  // rotation channels on distinct axes, none constant, and every bone outside its subtree is
  // constant (the root; BVH: also the hips under a dummy root). Every other bone's channels are
  // relative to its parent, so they do not change (the format-5 decoder relies on it).
  int rigid_bone() const;
  // The marker `bone`'s translation channels put its point on (ChannelSolver::solve_translation).
  int translation_marker(int bone) const;

  // FK pose of this skeleton → markers (marker_count points, cm): the joint points first
  // (every bone's point in bone order, then the starts of ASF bones that translate), then
  // each turning bone's x and y markers.
  void markers_from_pose(const Pose& pose, Eigen::Vector3d* markers) const;

  // Markers → channel values of this skeleton (skeleton.channel_count() values). Each
  // turning bone's world rotation is the weighted Kabsch fit, about its realised pivot, of
  // the rest-pose vectors to the points it moves and of its two axis markers; it is then
  // projected onto the bone's dofs. Translation channels (the root's, BVH joints', ASF
  // bones' start) put the joint on its decoded point, an ASF `l` the bone's end as near to
  // its decoded point as its direction allows. Constant channels take their stored value and a bone whose
  // rotation channels are all constant is not fitted. `hint` (the previous frame, or null)
  // keeps Euler angles continuous. Exact when the markers are exact.
  //
  // SolveRules::Tracked: `tracker` (optional, one per motion, frames in order) carries each
  // bone's rotation to the next frame, where a few Newton steps from it replace the full polar
  // decomposition. SolveRules::Portable: the Newton steps start from the rotation the bone's
  // axis markers span (x, then y made orthogonal to it); `tracker` is scratch space only.
  struct Tracker {
    std::vector<Eigen::Quaterniond> rotation;  // per bone: the last frame's fitted rotation
    std::vector<Eigen::Quaterniond> turn;      // per bone: its turn over the last frame
    std::vector<char> valid;
    std::vector<Eigen::Matrix3d> world;        // scratch: realised world rotations
    std::vector<Eigen::Vector3d> point;        // scratch: realised points
  };
  void channels_from_markers(const Eigen::Vector3d* markers, double* frame, const double* hint = nullptr,
                             Tracker* tracker = nullptr) const;

  // SolveRules::Portable for kLanes frames at once (src/codec/markers_lanes.cpp): lane l of
  // markers[m] is marker m of the frame whose channels go to frames[l] (kLanes rows, each
  // skeleton.channel_count() values; a lane left unused points at scratch). Exactly the bits of
  // channels_from_markers on each frame, on every SimdTarget (codec/basis_product.hpp; Scalar:
  // channels_from_markers frame by frame).
  using LaneVector = lane_math::Vec3<Lanes>;
  using LaneMatrix = lane_math::Mat3<Lanes>;
  struct LaneScratch {
    std::vector<LaneMatrix> rotation;  // per bone: realised world rotations
    std::vector<LaneVector> point;     // per joint point: realised points
    std::vector<Eigen::Vector3d> frame_markers;  // one lane's markers (the Scalar target)
  };
  void channels_from_lane_markers(const LaneVector* markers, double* const* frames, LaneScratch& scratch) const;

 private:
  struct Target {
    int marker;             // index into the markers
    Eigen::Vector3d local;  // the same point in the bone's frame at rest, from its pivot, cm
  };
  int pivot_point(int bone) const;  // the joint point this bone turns about
  // SolveRules::Portable: the rotation fitted to h, by Newton from the frame of the bone's
  // axis markers x and y (relative to its pivot), else the polar factor.
  static Eigen::Matrix3d own_frame_rotation(const Eigen::Matrix3d& h, const Eigen::Vector3d& x, const Eigen::Vector3d& y);
  // channels_from_lane_markers's body, compiled once per SimdTarget.
  void solve_lanes(const LaneVector* markers, double* const* frames, LaneScratch& scratch) const;
  void solve_lanes_sse2(const LaneVector* markers, double* const* frames, LaneScratch& scratch) const;
  void solve_lanes_avx2(const LaneVector* markers, double* const* frames, LaneScratch& scratch) const;
  void solve_lanes_avx512(const LaneVector* markers, double* const* frames, LaneScratch& scratch) const;

  std::shared_ptr<const Skeleton> skeleton_;
  double offset_cm_;
  SolveRules rules_;
  ChannelSolver solver_;
  ConstantChannels constants_;
  int point_count_ = 0;
  std::vector<int> first_value_;               // per bone: its first channel
  std::vector<int> start_point_;               // per bone: its start point (ASF bones that translate), or -1
  std::vector<char> translates_;               // per bone: its point from translation channels (root or BVH joint)
  std::vector<char> rotation_fixed_;           // per bone: every rotation channel constant
  std::vector<char> some_rotation_fixed_;      // per bone: some rotation channel constant
  std::vector<int> rotating_;                  // bones that turn (the root and bones with rotation dofs)
  std::vector<int> axis_marker_;               // per bone: its x marker (y is next), or -1
  std::vector<std::vector<Target>> targets_;   // per turning bone: points and axis markers
  std::vector<Eigen::Vector3d> vector_cm_;     // per bone: ASF length·direction, BVH offset (cm)
  std::vector<int> responsible_;               // per bone: the bone whose rotation it has
};

}  // namespace mocapz::codec
