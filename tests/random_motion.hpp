// Random *valid* motions (beside the fuzzers, which feed invalid ones): BVH skeletons of any
// shape with any channel subset and order per joint, position channels anywhere (constant or
// changing), zero-length bones, End Sites or bare leaves, units from mm to m, rates from 1 to
// 240 fps, lengths from one frame up, rotations past ±180° — what tests/test_property.cpp
// compresses with the real job and checks joint by joint against the tolerance.
#pragma once
#include <cstdint>
#include <string>

namespace mocapz::test {

struct RandomBvh {
  std::string text;          // the file
  double cm_per_unit = 1.0;  // its unit
  std::string description;   // joints, channels, frames, fps, unit: for a failure message
};

// The same seed gives the same file.
RandomBvh random_bvh(std::uint64_t seed);

}  // namespace mocapz::test
