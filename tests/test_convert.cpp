// AMC ↔ BVH conversion keeps every joint where it was (FK before and after, through the
// written text), on real CMU motions.
#include <gtest/gtest.h>

#include <sstream>

#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/convert.hpp"
#include "mocap/fk.hpp"
#include "mocap/motion_io.hpp"
#include "test_support.hpp"

using namespace mocapz;

namespace {
// Largest distance (cm) between each source bone's point and its converted point.
double max_point_error(const Motion& source, const Motion& converted, const std::vector<int>& map) {
  const std::vector<Eigen::Vector3d> a = joint_positions(source), b = joint_positions(converted);
  const std::size_t na = source.skeleton->bones.size(), nb = converted.skeleton->bones.size();
  double worst = 0;
  for (int f = 0; f < source.frame_count; ++f)
    for (std::size_t k = 0; k < na; ++k)
      worst = std::max(worst, (a[f * na + k] - b[f * nb + map[k]]).norm());
  return worst;
}

std::vector<MotionSource> pick(MotionFormat format, std::size_t limit) {
  std::vector<MotionSource> out;
  for (const MotionSource& s : discover_motions({test::shared_data_dir()}).sources)
    if (s.format == format && out.size() < limit) out.push_back(s);
  return out;
}
}  // namespace

TEST(Convert, AmcToBvhKeepsJointPositionsThroughText) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  for (const MotionSource& s : test::data_subset(pick(MotionFormat::Amc, 36))) {
    const Motion amc = load_motion(s, {}, cache);
    const Conversion c = amc_to_bvh(amc);
    EXPECT_LT(max_point_error(amc, c.motion, c.point_of_source_bone), 1e-6) << s.name;
    // Through the BVH text: the reader's joint order may differ, so compare by name.
    const Motion back = parse_bvh(write_bvh(c.motion), "converted.bvh");
    std::vector<int> map(c.point_of_source_bone.size());
    for (std::size_t k = 0; k < map.size(); ++k) {
      map[k] = back.skeleton->find_bone(c.motion.skeleton->bones[c.point_of_source_bone[k]].name);
      ASSERT_GE(map[k], 0) << s.name;
    }
    EXPECT_LT(max_point_error(amc, back, map), 1e-4) << s.name;
  }
}

TEST(Convert, BvhToAmcKeepsJointPositionsThroughText) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  for (const MotionSource& s : pick(MotionFormat::Bvh, 8)) {
    const Motion bvh = load_motion(s, {}, cache);
    const Conversion c = bvh_to_amc(bvh);
    EXPECT_LT(max_point_error(bvh, c.motion, c.point_of_source_bone), 1e-6) << s.name;
    auto skeleton = std::make_shared<const Skeleton>(parse_asf(write_asf(*c.motion.skeleton), "converted.asf"));
    const Motion back = parse_amc(write_amc(c.motion), "converted.amc", skeleton, c.motion.fps);
    EXPECT_LT(max_point_error(bvh, back, c.point_of_source_bone), 1e-4) << s.name;
  }
}

TEST(Convert, PositionsCsvHasOneRowPerFrameAndBone) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  const MotionSource s = pick(MotionFormat::Amc, 1).at(0);
  const Motion m = load_motion(s, {}, cache);
  std::ostringstream out;
  write_positions_csv(m, out);
  const std::string text = out.str();
  EXPECT_EQ(text.rfind("frame,joint,x,y,z\n", 0), 0u);
  const auto rows = std::count(text.begin(), text.end(), '\n') - 1;
  EXPECT_EQ(rows, static_cast<long>(m.frame_count * m.skeleton->bones.size()));
}
