// Conversion between ASF/AMC and BVH through world poses, so both describe the same joint
// positions (ChannelSolver does the pose → channels step), and joint positions as CSV.
#pragma once
#include <ostream>
#include <vector>

#include "mocap/skeleton.hpp"

namespace mocapz {

struct Conversion {
  Motion motion;
  // For each joint point of the source skeleton (fk.hpp: its bones, then ASF start points),
  // the joint point of the converted skeleton that is the same point (what tests and the
  // error metric compare), or -1.
  std::vector<int> point_of_source_bone;
};

// The largest distance (cm) between a source joint and its converted point over every frame,
// and the source bone where it is: 1e-9-level for what the target format can express; more
// when it cannot (a BVH joint whose position channels change has no ASF equivalent below the
// root), which a caller must report rather than write.
struct ConversionError {
  double max_cm = 0;
  int bone = -1;
};
ConversionError conversion_error(const Motion& source, const Conversion& conversion);

// ASF/AMC → BVH in centimetres: one BVH joint per ASF bone, placed at the bone's start,
// channels `Zrotation Yrotation Xrotation` (root also `X/Y/Zposition`), End Sites at the
// ends of leaf bones.
Conversion amc_to_bvh(const Motion& amc);

// BVH → ASF/AMC (`length 0.45`, degrees): one ASF bone per BVH joint or End Site, spanning
// parent joint → joint; it carries its parent joint's rotation as `rx ry rz`. A joint with
// several children gives each child bone the same values.
Conversion bvh_to_amc(const Motion& bvh);

// `frame,joint,x,y,z` (cm), a header line first, one row per frame and bone point.
void write_positions_csv(const Motion& motion, std::ostream& out);

}  // namespace mocapz
