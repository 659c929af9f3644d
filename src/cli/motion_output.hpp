// Writing a decoded motion where the user asked: .amc (+ its .asf), .bvh or .csv, converting
// between AMC and BVH when the motion came in the other format. Every file goes through an
// OutputFolder: nothing is written outside it (docs/SECURITY.md).
#pragma once
#include <string>

#include "mocap/skeleton.hpp"
#include "output_folder.hpp"

namespace mocapz::cli {

// `relative` is the output's path under `folder` ('/'-separated); the ASF of an AMC output
// goes beside it. `original_asf_text` (may be empty) is written verbatim as that .asf when
// the motion's skeleton is the archive's own ASF, so the skeleton comes back byte for byte.
// Throws UsageError for an extension other than .amc, .bvh, .csv (before any write),
// FormatLimitError for a motion that format cannot hold, std::ios_base::failure when a file
// cannot be written.
void write_motion_file(const Motion& motion, const OutputFolder& folder, const std::string& relative,
                       const std::string& original_asf_text);

// The same for a path the user gave: written in its folder, under its file name.
void write_motion_file(const Motion& motion, const std::string& path, const std::string& original_asf_text);

}  // namespace mocapz::cli
