// Motions of every layout the tests decode, parsed and handed to a visitor one at a time:
// the exporter layouts of bvh_layouts.hpp and asf_layouts.hpp (made from the first 150 frames
// of the shared 02_01 BVH and 01_01 AMC; needs the shared data) and random valid motions of
// random_motion.hpp (a BVH and an ASF/AMC per seed).
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "mocap/skeleton.hpp"

namespace mocapz::test {

using MotionVisitor = std::function<void(const std::string& name, const Motion& motion)>;

// Every exporter layout, BVH ones first; returns how many it visited.
int for_each_layout_motion(const MotionVisitor& visit);
// For seeds 1..seeds, the random BVH then the random ASF/AMC of that seed.
void for_each_random_motion(std::uint64_t seeds, const MotionVisitor& visit);

}  // namespace mocapz::test
