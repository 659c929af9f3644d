// What writing a motion's numbers with a given count of significant digits does to its joints
// (the AMC and BVH writers write the source file's digits; docs/PIPELINE.md, "The extract
// command and the fix-up stream").
// `mocapz extract` keeps a file within the archive's tolerance with these: the cheap bound
// first, the exact FK comparison only when the bound leaves too little room.
#pragma once
#include "mocap/skeleton.hpp"

namespace mocapz {

// v as the writers' text with `digits` significant digits (1..17) reads back.
double round_significant(double v, int digits);
// The most that text moves any value of magnitude <= `magnitude`: half a unit of its last digit
// at the exponent of `magnitude` (correct rounding), plus the read-back's half binary ulp.
double largest_rounding(double magnitude, int digits);

// An upper bound (cm) on how far any joint point of `motion` moves when each of its values is
// replaced by its text with `digits` significant digits. No FK: per channel the largest
// rounding of any of its values, carried to each point by the longest distance from the
// channel's pivot (rest vectors plus the largest translations and stretches). Rigorous for
// every skeleton the FK model holds (the argument: docs/PIPELINE.md, as above).
double rounding_bound_cm(const Motion& motion, int digits);

// The largest move (cm) itself: every frame through FK as it is and rounded.
double rounding_error_cm(const Motion& motion, int digits);

}  // namespace mocapz
