// Fix-ups (docs/METHOD.md §4.8): PCA and the Bezier fit smooth away toes, fingers and capture
// glitches, so a sparse stream of exact corrections is what makes a guaranteed max error
// affordable. A fix-up adds whole quantisation steps to one bone's channels in one frame.
// Steps come from the skeleton and the settings alone (the decoder recomputes them):
// a rotation step moves the bone's farthest direct point by fixup_step_fraction·tolerance
// (formats 1–3: a quarter of the slack (1 − trigger)·tolerance), a translation step likewise.
#pragma once
#include <vector>

#include "codec/model.hpp"
#include "codec/settings.hpp"
#include "mocap/channel_solver.hpp"
#include "mocap/fk.hpp"

namespace mocapz::codec {

// Per channel of `skeleton` (model order): the fix-up step, degrees or file length units,
// halved `refinement` times (a motion whose fix-ups at the plain steps leave a joint over the
// tolerance, e.g. down a long chain of quantised rotations, is fixed again at finer steps).
std::vector<double> fixup_steps(const Skeleton& skeleton, const CodecSettings& settings, int refinement = 0);
constexpr int kMaxFixupRefinement = 6;

// Adds every fix-up of `fixups` to `values` (frame_count × channels); `offsets` is
// Skeleton::channel_offsets().
void apply_fixups(const std::vector<FixUp>& fixups, const std::vector<double>& steps, int channel_count,
                  double* values, const std::vector<int>& offsets);
// The same for a window of frames: `values` holds frames [first_frame, first_frame + frame_count).
void apply_fixups(const std::vector<FixUp>& fixups, const std::vector<double>& steps, int channel_count,
                  double* values, const std::vector<int>& offsets, int first_frame, int frame_count);

// Encoder side: finds fix-ups for one frame so that every joint point of `decoded` is within
// the tolerance of `original` (the original pose's FK), adding them to `decoded` in place
// exactly as apply_fixups will. Returns false if even correcting every bone left a joint
// over the tolerance (then the caller must report it: never silently over budget).
class FixUpFinder {
 public:
  // Channels flagged in `constants` (the motion's, or null) are exact already: never fixed.
  FixUpFinder(const Skeleton& skeleton, const CodecSettings& settings, const ConstantChannels* constants = nullptr,
              int refinement = 0);
  // `final_errors` (optional) receives each joint point's final error, cm. `original_values`
  // (the frame's channels, optional) is the last resort: when correcting every bone against
  // the original pose still leaves a joint over, the channels themselves are coded.
  // `placed` is `decoded`'s FK with every bone's local transform (ForwardKinematics::compute_lanes).
  bool fix_frame(int frame, const Pose& original, const ForwardKinematics::Placed& placed, double* decoded,
                 std::vector<FixUp>& out, std::vector<double>* final_errors = nullptr,
                 const double* original_values = nullptr);
  const std::vector<double>& steps() const { return steps_; }

 private:
  // pose_ and errors_ follow values_ lazily: a bone is placed again only when something
  // reads it (exactly the numbers a full FK gives: the same operations on the same inputs).
  void mark_changed(int bone);  // its channels changed: its subtree is out of date
  void mark_all_stale();
  void place(int bone);          // its parent placed already
  void measure(int bone);        // its points' errors, from pose_
  void ensure_placed(int bone);  // and its ancestors, as needed
  double point_error(int point);  // cm, up to date
  double worst_error();           // every point brought up to date
  // Solves `bone` to turn as `target` (world) and its translation/length onto the original's
  // under its parent as decoded now; the change, in whole steps, into `values` and `delta`.
  void correct_bone(int bone, const Pose& original, const double* base, double* values,
                    std::vector<std::int32_t>& delta, const Eigen::Matrix3d& target);
  void step_search(const double* base, double* values, std::vector<std::vector<std::int32_t>>& delta);
  void aim_at_bad_points(const Pose& original, const double* base, double* values,
                         std::vector<std::vector<std::int32_t>>& delta);

  const Skeleton& skeleton_;
  ForwardKinematics fk_;
  ChannelSolver solver_;
  std::vector<double> steps_;
  std::vector<int> offsets_;
  int channels_;
  std::vector<std::uint8_t> fixed_;  // per channel: constant over the motion
  bool any_fixed_;
  std::vector<int> responsible_;  // per joint point: the bone with dofs whose channels move it
  std::vector<std::vector<int>> moved_points_;  // per bone: every joint point its channels move
  std::vector<int> start_point_;  // per bone: its start point (ASF bones that translate), or -1
  double tolerance_cm_, trigger_cm_;
  // The FK of the current values, kept bone by bone: a correction changes one bone's
  // channels, so only its own sin/cos and its subtree are recomputed, and those only when read.
  const double* values_ = nullptr;   // the frame being fixed
  const Pose* original_ = nullptr;   // its original pose
  Pose pose_;
  std::vector<ForwardKinematics::Local> locals_;  // per bone
  std::vector<std::uint8_t> stale_;  // per bone: its channels changed since locals_ was made
  std::vector<std::uint8_t> dirty_;  // per bone: its pose_ and point errors are out of date
  std::vector<std::vector<int>> subtree_;  // per bone: itself and its descendants, in order
  std::vector<int> point_bone_;      // per joint point: the bone that places it
  std::vector<int> turner_;          // per joint point: the nearest bone whose rotation turns it
  std::vector<int> pivot_;           // per bone: the point it turns about
  std::vector<double> errors_;       // per joint point: distance to the original, cm
  // fix_frame's scratch: the frame as decoded, its steps per bone, the bones a pass corrects,
  // a bone's solved channels.
  std::vector<double> base_;
  std::vector<std::vector<std::int32_t>> delta_;
  std::vector<char> marked_;
  std::vector<double> trial_;
};

}  // namespace mocapz::codec
