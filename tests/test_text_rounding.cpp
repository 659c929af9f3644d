// What the source's significant digits do to the joints (mocap/text_rounding.hpp): the
// arithmetic rounding is the writers' text read back, and the FK-free bound `mocapz extract`
// trusts is never below the move measured through FK — on CMU motions, every exporter layout
// (translations below the root, ASF stretches and translated starts) and random skeletons.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "layout_motions.hpp"
#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/text_rounding.hpp"
#include "test_support.hpp"

using namespace mocapz;

namespace {

// Per motion the bound and the measured move at a few digit counts; returns how many (motion,
// digits) pairs moved a joint at all (a bound over nothing checks nothing).
int expect_bound_holds(const std::string& name, const Motion& motion, double* tightest = nullptr) {
  int moved = 0;
  for (int digits : {2, 3, 4, 6}) {
    const double bound = rounding_bound_cm(motion, digits), measured = rounding_error_cm(motion, digits);
    EXPECT_TRUE(std::isfinite(bound)) << name << " at " << digits << " digits";
    EXPECT_GE(bound, measured) << name << " at " << digits << " digits";
    if (measured > 1e-6) {
      ++moved;
      if (tightest) *tightest = std::max(*tightest, bound / measured);
    }
  }
  return moved;
}

}  // namespace

TEST(TextRounding, LargestRoundingBoundsEveryValueBelowIt) {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0), below(0.0, 1.0);
  std::uniform_int_distribution<int> exponent(-30, 30), digit_count(1, 17);
  for (int i = 0; i < 200000; ++i) {
    const double largest = mantissa(random) * std::pow(10.0, exponent(random));
    const int digits = digit_count(random);
    const double step = largest_rounding(std::abs(largest), digits);
    for (double v : {largest, largest * below(random)})
      ASSERT_LE(std::abs(v - round_significant(v, digits)), step) << v << " under " << largest << " at " << digits << " digits";
  }
  // At a power of ten and just below it (9.9999996 → 10.0000 at 6 digits).
  EXPECT_NEAR(largest_rounding(10.0, 6), 0.5e-4, 1e-14);
  EXPECT_NEAR(largest_rounding(9.9999996, 6), 0.5e-5, 1e-14);
  EXPECT_LE(std::abs(9.9999996 - round_significant(9.9999996, 6)), 0.5e-5);
  EXPECT_EQ(largest_rounding(0.0, 6), 0.0);
}

TEST(TextRounding, BoundHoldsOnCmuMotions) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const std::string dir = test::shared_data_dir();
  auto skeleton = std::make_shared<const Skeleton>(read_asf(dir + "/cmu/135/135.asf"));
  double tightest = 0;  // (6 digits, the files' own, move no joint by 1e-6 cm)
  EXPECT_GE(expect_bound_holds("135_06", read_amc(dir + "/cmu/135/135_06.amc", skeleton, 120.0), &tightest), 3);
  EXPECT_GE(expect_bound_holds("02_01", read_bvh(dir + "/cmu-bvh/02/02_01.bvh"), &tightest), 3);
  std::printf("bound / measured: at most %.1f\n", tightest);
  // Not a promise, a check the bound is of use: within two orders of magnitude of the move.
  EXPECT_LT(tightest, 100.0);
}

TEST(TextRounding, BoundHoldsOnEveryLayoutAndRandomSkeletons) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  int moved = 0;
  const int tried = test::for_each_layout_motion(
      [&](const std::string& name, const Motion& motion) { moved += expect_bound_holds(name, motion); });
  EXPECT_GE(moved, tried * 3);
  int random_moved = 0;
  test::for_each_random_motion(
      20, [&](const std::string& name, const Motion& motion) { random_moved += expect_bound_holds(name, motion); });
  EXPECT_GE(random_moved, 60);
}
