// BVH layouts seen in real databases, made from a real motion: each rewrites the same motion
// (a shared CMU BVH) into another layout — a dummy root, position channels on every joint,
// other Euler orders, zero-length bones, units, text quirks — re-solving the channels so that
// every original joint stays where it was (checked by FK in tests/test_layouts.cpp). Only the
// stretching layout changes the motion itself (bones that change length).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "mocap/skeleton.hpp"

namespace mocapz::test {

struct BvhLayout {
  std::string name;          // file stem, e.g. "dummy_root"
  std::string text;          // the BVH file
  double cm_per_unit = 1.0;  // what its lengths are in
  // Whether every joint of the source keeps its position (false: the motion is another one).
  bool same_motion = true;
  // Source joint name -> its name in this layout (renamed joints; identity otherwise).
  std::function<std::string(const std::string&)> rename = [](const std::string& s) { return s; };
};

// Every layout of issue 12's list, from `source` (a BVH motion in cm).
std::vector<BvhLayout> bvh_layouts(const Motion& source);

// The first `frames` frames of `motion`.
Motion first_frames(const Motion& motion, int frames);

}  // namespace mocapz::test
