// ASF skeletons whose bones translate (issue 12): ASF allows `tx ty tz` and `l` (a length
// change) on any bone. Made from a shared CMU ASF/AMC: the same motion with such dofs added at
// zero (FK must not move a joint), then with them moving (sliding shoulders, a stretching
// arm, a bone with translations only, one with `l` only) — what tests/test_asf_layouts.cpp
// reads back, compresses with the real job and checks joint point by joint point.
#pragma once
#include <string>
#include <vector>

#include "mocap/skeleton.hpp"

namespace mocapz::test {

struct AsfLayout {
  std::string name;      // file stem, e.g. "sliding_joints"
  std::string asf, amc;  // the two files
  bool same_motion;      // every joint of the source where it was (the added dofs are 0)
};

// From `source` (a CMU AMC motion on its ASF skeleton).
std::vector<AsfLayout> asf_layouts(const Motion& source);

}  // namespace mocapz::test
