// Virtual markers (Arikan's "flags", DESIGN.md §2): every bone that has rotation dofs gets
// three points rigidly attached to its frame — its origin and two points `offset_cm` along
// its local x and y axes — placed on a *canonical* skeleton of the topology, so the same
// pose of two subjects gives the same markers. Positions are linear, so PCA on them is
// meaningful and errors are in centimetres.
//
// What is kept: the world rotation of each bone with rotation dofs (bones without dofs copy
// their parent's, so their markers would only repeat it) and the root position. Bone
// origins shared by siblings are stored once. Decoding (markers → rotations by Kabsch →
// channels on the subject's own skeleton) inverts this exactly at full precision.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "mocap/fk.hpp"
#include "mocap/skeleton.hpp"

namespace mocapz::codec {

// Skeletons with the same bones, parents and dof lists share a topology (all CMU ASF
// subjects do); the key names it.
std::string topology_key(const Skeleton& skeleton);

class MarkerLayout {
 public:
  // `canonical` fixes the bone vectors (lengths, directions, offsets) used to place markers.
  MarkerLayout(std::shared_ptr<const Skeleton> canonical, double offset_cm);

  int marker_count() const { return static_cast<int>(marker_source_.size()); }
  int bone_count() const { return static_cast<int>(canonical_->bones.size()); }
  double offset_cm() const { return offset_cm_; }
  const Skeleton& canonical() const { return *canonical_; }

  // World pose (rotations of every bone, root position in cm) → markers (marker_count × 3).
  void markers_from_pose(const Pose& pose, Eigen::Vector3d* markers) const;

  // Markers → world rotations of the bones with rotation dofs (Kabsch, det-corrected) and
  // the root position; bones without dofs get their parent's rotation. Positions other than
  // the root's are left as the canonical FK of those rotations.
  void pose_from_markers(const Eigen::Vector3d* markers, Pose& pose) const;

 private:
  // A marker is a point of one bone's frame: origin (axis -1) or origin + offset·axis.
  struct MarkerSource {
    int bone;
    int axis;  // -1 origin, 0 x, 1 y
  };
  std::shared_ptr<const Skeleton> canonical_;
  double offset_cm_;
  std::vector<Eigen::Vector3d> bone_vector_cm_;  // canonical: from the bone's origin to its point
  std::vector<int> rotating_;                    // bones with rotation dofs (they own markers)
  std::vector<int> frame_bone_;                  // per bone: the bone whose rotation it has
  std::vector<MarkerSource> marker_source_;
  std::vector<int> origin_marker_;               // per rotating bone: its origin's marker
};

}  // namespace mocapz::codec
