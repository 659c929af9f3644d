// Acclaim AMC motion reader and writer.
#pragma once
#include <memory>
#include <string>
#include <string_view>

#include "mocap/skeleton.hpp"

namespace mocapz {

// Parses AMC text against its ASF skeleton. AMC stores no frame rate: `fps` is a setting.
// Strict: frame numbers consecutive, every bone with dofs exactly once per frame with the
// number of values its dofs declare, finite numbers, no unknown bone; errors name
// path:line:column, the expectation and what was found.
Motion parse_amc(std::string_view text, const std::string& path,
                 std::shared_ptr<const Skeleton> skeleton, double fps);
Motion read_amc(const std::string& path, std::shared_ptr<const Skeleton> skeleton, double fps);

// Writes AMC text (header lines, then frames in the motion's line order); `threads` as for
// write_bvh (mocap/bvh.hpp).
std::string write_amc(const Motion& motion, int threads = 1);

}  // namespace mocapz
