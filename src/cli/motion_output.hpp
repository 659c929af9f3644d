// Writing a decoded motion where the user asked: .amc (+ its .asf), .bvh or .csv, converting
// between AMC and BVH when the motion came in the other format.
#pragma once
#include <string>

#include "mocap/skeleton.hpp"

namespace mocapz::cli {

// `original_asf_text` (may be empty) is written verbatim as the .asf of an AMC output whose
// skeleton is the archive's own ASF, so the skeleton comes back byte for byte.
void write_motion_file(const Motion& motion, const std::string& path, const std::string& original_asf_text);

// Frames [first, last) of a motion.
Motion slice_frames(const Motion& motion, int first, int last);

}  // namespace mocapz::cli
