// Biovision BVH reader and writer.
#pragma once
#include <string>
#include <string_view>

#include "mocap/skeleton.hpp"

namespace mocapz {

struct BvhOptions {
  // BVH states no length unit. The shared CMU BVH files are in centimetres. Defaults to 1.
  double cm_per_unit = 1.0;
};

// Parses BVH text (HIERARCHY with one ROOT, JOINT / End Site, any channel order per joint,
// then MOTION with Frames and Frame Time). Strict: channel counts, braces, frame count
// against the lines, finite numbers; errors name path:line:column and the expectation.
// The skeleton's name is the file stem of `path`.
Motion parse_bvh(std::string_view text, const std::string& path, const BvhOptions& options = {});
Motion read_bvh(const std::string& path, const BvhOptions& options = {});

// Writes BVH text that parse_bvh reads back to the same channels.
std::string write_bvh(const Motion& motion);

}  // namespace mocapz
