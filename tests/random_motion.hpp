// Random *valid* motions (beside the fuzzers, which feed invalid ones): BVH skeletons of any
// shape with any channel subset and order per joint, position channels anywhere (constant or
// changing), zero-length bones, End Sites or bare leaves, units from mm to m; ASF skeletons
// with any axis and dof subset and order per bone, `tx ty tz` and `l` on any bone, lengths in
// any unit, angles in degrees or radians; rates from 1 to 240 fps, lengths from one frame up,
// rotations past ±180° — what tests/test_property.cpp compresses with the real job and checks
// joint point by joint point against the tolerance.
#pragma once
#include <cstdint>
#include <string>

namespace mocapz::test {

struct RandomMotion {
  std::string text;          // the BVH or AMC file
  std::string asf;           // the AMC's skeleton (empty: a BVH)
  double cm_per_unit = 1.0;  // its unit (BVH: what the job must be told; ASF: in the file)
  double fps = 120.0;        // its rate (AMC: what the job must be told; BVH: in the file)
  std::string description;   // bones, channels, frames, fps, unit: for a failure message
};

// The same seed gives the same files.
RandomMotion random_bvh(std::uint64_t seed);
RandomMotion random_asf_amc(std::uint64_t seed);

}  // namespace mocapz::test
