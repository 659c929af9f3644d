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

// The message is built only when the check fails (it is on every input's hot path).
#define FUZZ_CHECK(ok, message)                   \
  do {                                            \
    if (!(ok)) ::mocapz_fuzz::fail(message);      \
  } while (false)

// Same bits (so -0 != 0, and a NaN equals itself only with the same payload).
inline bool same(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

inline std::string show_pair(double a, double b) {
  char buf[96];
  std::snprintf(buf, sizeof buf, " (%.17g vs %.17g)", a, b);
  return buf;
}

#define FUZZ_CHECK_SAME(a, b, what)                                          \
  do {                                                                       \
    const double fuzz_a_ = (a), fuzz_b_ = (b);                               \
    if (!::mocapz_fuzz::same(fuzz_a_, fuzz_b_))                              \
      ::mocapz_fuzz::fail((what) + ::mocapz_fuzz::show_pair(fuzz_a_, fuzz_b_)); \
  } while (false)

#define FUZZ_CHECK_SAME3(a, b, what)                                     \
  do {                                                                   \
    for (int fuzz_i_ = 0; fuzz_i_ < 3; ++fuzz_i_)                        \
      FUZZ_CHECK_SAME((a)[fuzz_i_], (b)[fuzz_i_],                        \
                      (what) + ("[" + std::to_string(fuzz_i_) + "]"));   \
  } while (false)

// Every field of the skeleton model, floating point values bit for bit.
inline void check_same(const mocapz::Skeleton& a, const mocapz::Skeleton& b) {
  FUZZ_CHECK(a.format == b.format, "skeleton format");
  FUZZ_CHECK(a.name == b.name, "skeleton name '" + a.name + "' vs '" + b.name + "'");
  FUZZ_CHECK_SAME(a.cm_per_unit, b.cm_per_unit, std::string("cm_per_unit"));
  FUZZ_CHECK(a.asf_version == b.asf_version, "asf_version");
  FUZZ_CHECK_SAME(a.asf_mass, b.asf_mass, std::string("asf_mass"));
  FUZZ_CHECK_SAME(a.asf_length, b.asf_length, std::string("asf_length"));
  FUZZ_CHECK(a.asf_angle_radians == b.asf_angle_radians, "asf_angle_radians");
  FUZZ_CHECK(a.asf_documentation == b.asf_documentation, "asf_documentation");
  FUZZ_CHECK(a.header_comments == b.header_comments, "header_comments");
  FUZZ_CHECK_SAME3(a.root_position, b.root_position, std::string("root_position"));
  FUZZ_CHECK(a.bones.size() == b.bones.size(),
             "bone count " + std::to_string(a.bones.size()) + " vs " + std::to_string(b.bones.size()));
  for (std::size_t i = 0; i < a.bones.size(); ++i) {
    const mocapz::Bone& x = a.bones[i];
    const mocapz::Bone& y = b.bones[i];
    auto at = [&](const char* field) {
      return "bone " + std::to_string(i) + " ('" + x.name + "') " + field;
    };
    FUZZ_CHECK(x.name == y.name, at("name vs '") + y.name + "'");
    FUZZ_CHECK(x.parent == y.parent,
               at("parent ") + std::to_string(x.parent) + " vs " + std::to_string(y.parent));
    FUZZ_CHECK(x.dofs == y.dofs, at("dofs"));
    FUZZ_CHECK(x.asf_id == y.asf_id, at("asf_id"));
    FUZZ_CHECK_SAME3(x.direction, y.direction, at("direction"));
    FUZZ_CHECK_SAME(x.length, y.length, at("length"));
    FUZZ_CHECK_SAME3(x.axis_deg, y.axis_deg, at("axis_deg"));
    FUZZ_CHECK(x.axis_order == y.axis_order, at("axis_order ") + x.axis_order + " vs " + y.axis_order);
    FUZZ_CHECK(x.limits.size() == y.limits.size(), at("limit count"));
    for (std::size_t k = 0; k < x.limits.size(); ++k) {
      FUZZ_CHECK_SAME(x.limits[k].min, y.limits[k].min, at("limit ") + std::to_string(k) + " min");
      FUZZ_CHECK_SAME(x.limits[k].max, y.limits[k].max, at("limit ") + std::to_string(k) + " max");
    }
    FUZZ_CHECK(x.extra_lines == y.extra_lines, at("extra_lines"));
    FUZZ_CHECK_SAME3(x.offset, y.offset, at("offset"));
    FUZZ_CHECK(x.end_site == y.end_site, at("end_site"));
  }
}

// Every field of the motion model (the skeletons compared with check_same above).
inline void check_same(const mocapz::Motion& a, const mocapz::Motion& b) {
  FUZZ_CHECK(a.skeleton && b.skeleton, "motion without skeleton");
  check_same(*a.skeleton, *b.skeleton);
  FUZZ_CHECK_SAME(a.fps, b.fps, std::string("fps"));
  FUZZ_CHECK(a.frame_count == b.frame_count, "frame_count " + std::to_string(a.frame_count) +
                                                 " vs " + std::to_string(b.frame_count));
  FUZZ_CHECK(a.values.size() == static_cast<std::size_t>(a.frame_count) *
                                    static_cast<std::size_t>(a.channel_count()),
             "values size is not frame_count x channel_count");
  FUZZ_CHECK(a.values.size() == b.values.size(), "values size " + std::to_string(a.values.size()) +
                                                     " vs " + std::to_string(b.values.size()));
  for (std::size_t i = 0; i < a.values.size(); ++i)
    FUZZ_CHECK_SAME(a.values[i], b.values[i], "values[" + std::to_string(i) + "]");
  FUZZ_CHECK(a.header_lines == b.header_lines, "header_lines");
  FUZZ_CHECK(a.amc_line_order == b.amc_line_order, "amc_line_order");
  FUZZ_CHECK(a.first_frame_number == b.first_frame_number, "first_frame_number");
}

}  // namespace mocapz_fuzz
