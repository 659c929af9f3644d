// Biovision BVH reader and writer.
#pragma once
#include <string>
#include <string_view>

#include "mocap/skeleton.hpp"

namespace mocapz {

struct BvhOptions {
  // BVH states no length unit. The shared CMU BVH files are in centimetres. Defaults to 1.
  double cm_per_unit = 1.0;
  // The range accepted (micrometres to ten-metre units): outside it the positions would
  // underflow or overflow long before any real capture needs it.
  static constexpr double kMinCmPerUnit = 1e-4, kMaxCmPerUnit = 1e4;
  static bool valid_cm_per_unit(double v) { return v >= kMinCmPerUnit && v <= kMaxCmPerUnit; }
  // Guess the unit from the skeleton's size instead (guess_bvh_unit); cm_per_unit is ignored.
  bool guess_unit = false;
};

// The length unit of a BVH skeleton guessed from its size: the one of mm, cm, inch and m that
// makes the extent of its rest pose (the larger side of its bounding box: height or span;
// the first frame when the rest pose is a point) closest to a human's 170 cm. `sure` is false
// when that is far from any human size or when two units come close (a child in cm and an
// adult in inches differ by 2.54): then the caller should warn and ask for the unit.
struct BvhUnitGuess {
  double cm_per_unit = 1.0;
  const char* unit = "cm";
  double extent_units = 0;  // the extent measured, in file units
  bool sure = false;
};
BvhUnitGuess guess_bvh_unit(const Skeleton& skeleton, const double* first_frame = nullptr);

// Parses BVH text (HIERARCHY with one ROOT, JOINT / End Site, any channel order per joint,
// then MOTION with Frames and Frame Time). Strict: channel counts, braces, frame count
// against the lines, finite numbers; errors name path:line:column and the expectation.
// The skeleton's name is the file stem of `path`.
//
// Model mapping: bones[0] is the ROOT, then every JOINT and End Site in file (depth-first)
// order; Bone::offset is the OFFSET (file units), Bone::dofs the CHANNELS in listed order
// (names matched case-insensitively). An End Site is a Bone with end_site = true, no dofs,
// named "<parent>_End" ("_End2", ... when that name is taken). Motion::values are the motion
// lines as they are (one line = one frame, channel_count values). Motion::fps = 1 / Frame
// Time, snapped to the integer when within 1e-4 relative (0.00833333 -> 120 exactly).
// Motion::header_lines[0] keeps the original Frame Time text (e.g. "0.00833333"); write_bvh
// writes it back when it still gives motion.fps, so a rewrite is lossless.
// Accepts LF, CRLF and mixed line ends, tabs, a UTF-8 BOM, '{' on the keyword's line,
// joints with `CHANNELS 0`, translation channels on any joint and any channel order.
// Throws InputError for any malformed input (never guesses); ContractViolation for a bad
// `options.cm_per_unit`.
Motion parse_bvh(std::string_view text, const std::string& path, const BvhOptions& options = {});
Motion read_bvh(const std::string& path, const BvhOptions& options = {});

// Writes BVH text that parse_bvh reads back to the same channels: tab-indented HIERARCHY,
// LF line ends, numbers in shortest round-trip form (std::to_chars), so that
// read -> write -> read is bit-exact. Joints are written depth-first (children in index
// order) and each frame's values in that order. Frame Time: header_lines[0] when it matches
// fps (see above), else the shortest decimal that reads back to exactly `fps` (integer
// rates always do; a rate like 29.97 may come back 1 ulp off, as not every double is 1/t).
// FormatLimitError for names BVH cannot hold (empty, unwritable or duplicate) and more than
// 6 channels; ContractViolation for a model that is not one (no channels, several roots,
// children or channels on an End Site, values size mismatch). `threads`: how many threads may
// format the frames (the caller's and side threads: mocap/side_threads.hpp); the same text
// at any count.
std::string write_bvh(const Motion& motion, int threads = 1);

// The frame rate of a BVH `Frame Time`: 1 / frame_time, snapped to the nearest integer
// when within 1e-4 relative of it (0.00833333 s -> 120 exactly), so the usual rates compare
// equal. What parse_bvh stores as Motion::fps; write_bvh picks a Frame Time that gives it.
double bvh_fps(double frame_time);

}  // namespace mocapz
