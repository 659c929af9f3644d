// A skeleton, and a motion without its values, to and from bytes (mocap/bytes.hpp: for the
// same build only), exactly: an MPI job's process sends the motions it parsed to the others
// (docs/PIPELINE.md "Across machines").
#pragma once
#include <cstdint>
#include <vector>

#include "mocap/skeleton.hpp"

namespace mocapz {

void put_skeleton(std::vector<std::uint8_t>& out, const Skeleton& skeleton);
Skeleton take_skeleton(const std::uint8_t*& in, const std::uint8_t* end);

// Everything of `motion` but its values and its skeleton (sent on their own).
void put_motion_details(std::vector<std::uint8_t>& out, const Motion& motion);
void take_motion_details(const std::uint8_t*& in, const std::uint8_t* end, Motion& motion);

}  // namespace mocapz
