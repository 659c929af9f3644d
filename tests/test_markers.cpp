// Virtual markers on real CMU motions: pose → markers → pose → channels on the subject's own
// skeleton gives back every joint position (the decoder's inverse is exact).
#include <gtest/gtest.h>

#include <set>

#include "codec/markers.hpp"
#include "mocap/channel_solver.hpp"
#include "mocap/fk.hpp"
#include "mocap/motion_io.hpp"
#include "test_support.hpp"

using namespace mocapz;

TEST(Markers, AllCmuSubjectsShareOneTopology) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  std::set<std::string> asf, bvh;
  for (const MotionSource& s : discover_motions({test::shared_data_dir()}).sources) {
    const Motion m = load_motion(s, {}, cache);
    (s.format == MotionFormat::Amc ? asf : bvh).insert(codec::topology_key(*m.skeleton));
  }
  EXPECT_EQ(asf.size(), 1u);
  EXPECT_EQ(bvh.size(), 1u);
}

TEST(Markers, RoundTripThroughMarkersIsExactOnEverySharedMotion) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  std::shared_ptr<const Skeleton> canonical_asf, canonical_bvh;
  for (const MotionSource& s : discover_motions({test::shared_data_dir()}).sources) {
    const Motion m = load_motion(s, {}, cache);
    auto& canonical = s.format == MotionFormat::Amc ? canonical_asf : canonical_bvh;
    if (!canonical) canonical = m.skeleton;  // another subject's skeleton places the markers
    const codec::MarkerLayout layout(canonical, 8.0);
    ForwardKinematics fk(*m.skeleton);
    ChannelSolver solver(*m.skeleton);
    std::vector<Eigen::Vector3d> markers(layout.marker_count());
    std::vector<double> decoded(m.channel_count()), previous(m.channel_count());
    Pose pose, back, check;
    double worst = 0;
    for (int f = 0; f < m.frame_count; f += 3) {
      fk.compute(m.frame(f), pose);
      layout.markers_from_pose(pose, markers.data());
      layout.pose_from_markers(markers.data(), back);
      back.position[0] = pose.position[0];
      solver.solve(back, decoded.data(), f > 0 ? previous.data() : nullptr);
      previous = decoded;
      fk.compute(decoded.data(), check);
      for (int k = 0; k < fk.bone_count(); ++k) worst = std::max(worst, (check.position[k] - pose.position[k]).norm());
    }
    EXPECT_LT(worst, 1e-6) << s.name;
  }
}

TEST(Markers, CmuLayoutStoresSharedOriginsOnce) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  const auto skeleton = cache.get(test::shared_data_dir() + "/cmu/01/01.asf");
  const codec::MarkerLayout layout(skeleton, 8.0);
  int rotating = 0;
  for (const Bone& b : skeleton->bones) rotating += (b.parent < 0 || !b.dofs.empty()) ? 1 : 0;
  // Two axis markers per rotating bone, plus fewer origins than bones (siblings share).
  EXPECT_GT(layout.marker_count(), 2 * rotating);
  EXPECT_LT(layout.marker_count(), 3 * rotating);
}
