// Shared helpers of the fuzz targets: bit-exact comparisons that abort() with a message
// naming what differs, so a failed round trip is a libFuzzer crash with a readable reason.
#pragma once
#include <Eigen/Core>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "mocap/skeleton.hpp"

namespace mocapz_fuzz {

[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "\n*** fuzz property violated: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// MOCAPZ_FUZZ_VERBOSE=1 prints why each input was rejected (to check what seeds reach).
inline void note(const char* what, const char* detail) {
  static const bool verbose = std::getenv("MOCAPZ_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "%s: %s\n", what, detail);
}

inline void check(bool ok, const std::string& what) {
  if (!ok) fail(what);
}

// Known, reported reader bugs (docs/RELIABILITY.md lists them with their regression files).
// MOCAPZ_FUZZ_SKIP_KNOWN=id[,id...] (or "all") makes a target return early on the inputs that
// hit one of those bugs, so fuzzing goes on past it until the reader is fixed; unset, every
// property is checked on every input.
inline bool skip_known(const char* id) {
  static const std::string list = [] {
    const char* v = std::getenv("MOCAPZ_FUZZ_SKIP_KNOWN");
    return "," + std::string(v ? v : "") + ",";
  }();
  return list.find(",all,") != std::string::npos ||
         list.find("," + std::string(id) + ",") != std::string::npos;
}

// Known bug "trailing-cr": a verbatim line read from "...\r\r\n" keeps one '\r', which the
// rewrite ("...\r\n") loses.
inline bool any_ends_in_cr(const std::vector<std::string>& lines) {
  for (const std::string& l : lines)
    if (!l.empty() && l.back() == '\r') return true;
  return false;
}

// Same bits (so -0 != 0, and a NaN equals itself only with the same payload).
inline bool same(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

inline void check_same(double a, double b, const std::string& what) {
  if (!same(a, b)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, " (%.17g vs %.17g)", a, b);
    fail(what + buf);
  }
}

inline void check_same(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const std::string& what) {
  for (int i = 0; i < 3; ++i) check_same(a[i], b[i], what + "[" + std::to_string(i) + "]");
}

inline void check_same(const std::vector<double>& a, const std::vector<double>& b,
                       const std::string& what) {
  check(a.size() == b.size(), what + ": size " + std::to_string(a.size()) + " vs " +
                                  std::to_string(b.size()));
  for (std::size_t i = 0; i < a.size(); ++i) check_same(a[i], b[i], what + "[" + std::to_string(i) + "]");
}

// Every field of the skeleton model, floating point values bit for bit.
inline void check_same(const mocapz::Skeleton& a, const mocapz::Skeleton& b) {
  check(a.format == b.format, "skeleton format");
  check(a.name == b.name, "skeleton name '" + a.name + "' vs '" + b.name + "'");
  check_same(a.cm_per_unit, b.cm_per_unit, "cm_per_unit");
  check(a.asf_version == b.asf_version, "asf_version");
  check_same(a.asf_mass, b.asf_mass, "asf_mass");
  check_same(a.asf_length, b.asf_length, "asf_length");
  check(a.asf_angle_radians == b.asf_angle_radians, "asf_angle_radians");
  check(a.asf_documentation == b.asf_documentation, "asf_documentation");
  check(a.header_comments == b.header_comments, "header_comments");
  check_same(a.root_position, b.root_position, "root_position");
  check(a.bones.size() == b.bones.size(), "bone count " + std::to_string(a.bones.size()) + " vs " +
                                              std::to_string(b.bones.size()));
  for (std::size_t i = 0; i < a.bones.size(); ++i) {
    const mocapz::Bone& x = a.bones[i];
    const mocapz::Bone& y = b.bones[i];
    const std::string at = "bone " + std::to_string(i) + " ('" + x.name + "') ";
    check(x.name == y.name, at + "name vs '" + y.name + "'");
    check(x.parent == y.parent, at + "parent " + std::to_string(x.parent) + " vs " +
                                    std::to_string(y.parent));
    check(x.dofs == y.dofs, at + "dofs");
    check(x.asf_id == y.asf_id, at + "asf_id");
    check_same(x.direction, y.direction, at + "direction");
    check_same(x.length, y.length, at + "length");
    check_same(x.axis_deg, y.axis_deg, at + "axis_deg");
    check(x.axis_order == y.axis_order, at + "axis_order " + x.axis_order + " vs " + y.axis_order);
    check(x.limits.size() == y.limits.size(), at + "limit count");
    for (std::size_t k = 0; k < x.limits.size(); ++k) {
      check_same(x.limits[k].min, y.limits[k].min, at + "limit " + std::to_string(k) + " min");
      check_same(x.limits[k].max, y.limits[k].max, at + "limit " + std::to_string(k) + " max");
    }
    check(x.extra_lines == y.extra_lines, at + "extra_lines");
    check_same(x.offset, y.offset, at + "offset");
    check(x.end_site == y.end_site, at + "end_site");
  }
}

// Every field of the motion model (the skeletons compared with check_same above).
inline void check_same(const mocapz::Motion& a, const mocapz::Motion& b) {
  check(a.skeleton && b.skeleton, "motion without skeleton");
  check_same(*a.skeleton, *b.skeleton);
  check_same(a.fps, b.fps, "fps");
  check(a.frame_count == b.frame_count, "frame_count " + std::to_string(a.frame_count) + " vs " +
                                            std::to_string(b.frame_count));
  check(a.values.size() == static_cast<std::size_t>(a.frame_count) *
                               static_cast<std::size_t>(a.channel_count()),
        "values size is not frame_count x channel_count");
  check_same(a.values, b.values, "values");
  check(a.header_lines == b.header_lines, "header_lines");
  check(a.amc_line_order == b.amc_line_order, "amc_line_order");
  check(a.first_frame_number == b.first_frame_number, "first_frame_number");
}

}  // namespace mocapz_fuzz
