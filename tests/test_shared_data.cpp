// Real CMU motions: every shared file parses, FK preserves bone lengths, and the
// read → write → read round trip is exact (values 1e-6, FK joint positions 1e-4 cm).
#include <gtest/gtest.h>

#include <filesystem>

#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/fk.hpp"
#include "mocap/motion_io.hpp"
#include "test_support.hpp"

using namespace mocapz;

namespace {
Discovery shared_motions() { return discover_motions({test::shared_data_dir()}); }

Motion reread(const Motion& m, MotionFormat format) {
  if (format == MotionFormat::Bvh) {
    BvhOptions o;
    o.cm_per_unit = m.skeleton->cm_per_unit;
    return parse_bvh(write_bvh(m), m.skeleton->name + ".bvh", o);
  }
  auto skeleton = std::make_shared<const Skeleton>(parse_asf(write_asf(*m.skeleton), "rewritten.asf"));
  return parse_amc(write_amc(m), "rewritten.amc", skeleton, m.fps);
}
}  // namespace

TEST(SharedData, DiscoversAllHundredMotionsWithoutProblems) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const Discovery d = shared_motions();
  EXPECT_TRUE(d.problems.empty());
  int amc = 0, bvh = 0;
  for (const MotionSource& s : d.sources) (s.format == MotionFormat::Amc ? amc : bvh)++;
  EXPECT_EQ(amc, 36);
  EXPECT_EQ(bvh, 64);
}

TEST(SharedData, BoneLengthsArePreservedInEveryFrame) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  long long frames = 0;
  for (const MotionSource& s : shared_motions().sources) {
    const Motion m = load_motion(s, {}, cache);
    const Skeleton& sk = *m.skeleton;
    const int n = static_cast<int>(sk.bones.size());
    const std::vector<Eigen::Vector3d> p = joint_positions(m);
    // Rest length of the segment from the parent's point to the bone's point, cm.
    std::vector<double> rest(n, 0.0);
    for (int k = 1; k < n; ++k) {
      const Bone& b = sk.bones[k];
      // ASF directions are printed to 6 digits, so not exactly unit: the vector is what counts.
      rest[k] = (sk.format == SkeletonFormat::Asf ? Eigen::Vector3d(b.direction * b.length) : b.offset).norm() * sk.cm_per_unit;
    }
    for (int f = 0; f < m.frame_count; ++f) {
      for (int k = 1; k < n; ++k) {
        // A BVH child with translation channels may stretch: none of the shared files has one.
        const double len = (p[std::size_t(f) * n + k] - p[std::size_t(f) * n + sk.bones[k].parent]).norm();
        ASSERT_NEAR(len, rest[k], 1e-9 * std::max(1.0, rest[k])) << s.name << " frame " << f << " " << sk.bones[k].name;
      }
    }
    frames += m.frame_count;
  }
  EXPECT_EQ(frames, 42735 + 50293);
}

TEST(SharedData, CmuSkeletonUnitsAndHeights) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  for (const MotionSource& s : shared_motions().sources) {
    const Motion m = load_motion(s, {}, cache);
    const int n = static_cast<int>(m.skeleton->bones.size());
    const std::vector<Eigen::Vector3d> p = joint_positions(m);
    // An adult (joint centres span ~115–175 cm on CMU subjects; a unit slip is a factor 2.5 or more): the tallest span over the motion, with
    // the skeleton's own unit conversion, must be a human height.
    double tallest = 0;
    for (int f = 0; f < m.frame_count; ++f) {
      double lo = 1e9, hi = -1e9;
      for (int k = 0; k < n; ++k) {
        lo = std::min(lo, p[std::size_t(f) * n + k].y());
        hi = std::max(hi, p[std::size_t(f) * n + k].y());
      }
      tallest = std::max(tallest, hi - lo);
    }
    EXPECT_GT(tallest, 110.0) << s.name;
    EXPECT_LT(tallest, 230.0) << s.name;
  }
}

TEST(SharedData, RoundTripIsExactForEveryMotion) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  for (const MotionSource& s : test::data_subset(shared_motions().sources)) {
    const Motion a = load_motion(s, {}, cache);
    const Motion b = reread(a, s.format);
    ASSERT_EQ(a.frame_count, b.frame_count) << s.name;
    ASSERT_EQ(a.values.size(), b.values.size()) << s.name;
    for (std::size_t i = 0; i < a.values.size(); ++i) ASSERT_NEAR(a.values[i], b.values[i], 1e-6) << s.name << " value " << i;
    const std::vector<Eigen::Vector3d> pa = joint_positions(a), pb = joint_positions(b);
    ASSERT_EQ(pa.size(), pb.size());
    for (std::size_t i = 0; i < pa.size(); ++i) ASSERT_LT((pa[i] - pb[i]).norm(), 1e-4) << s.name;
  }
}
