// Virtual markers on real CMU motions: pose → markers → channels on the subject's own
// skeleton gives back every joint position (the decoder's inverse is exact), and the
// decoder fits positions, so a marker error does not grow along a chain.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "codec/markers.hpp"
#include "mocap/fk.hpp"
#include "mocap/motion_io.hpp"
#include "test_support.hpp"

using namespace mocapz;

TEST(Markers, AllCmuSubjectsShareOneTopology) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  std::set<std::string> asf, bvh;
  std::set<int> counts;
  for (const MotionSource& s : discover_motions({test::shared_data_dir()}).sources) {
    const Motion m = load_motion(s, {}, cache);
    (s.format == MotionFormat::Amc ? asf : bvh).insert(codec::topology_key(*m.skeleton));
    counts.insert(codec::MarkerLayout(m.skeleton, 8.0).marker_count());
  }
  EXPECT_EQ(asf.size(), 1u);
  EXPECT_EQ(bvh.size(), 1u);
  EXPECT_EQ(counts.size(), 2u);  // one marker count per topology
}

TEST(Markers, RoundTripThroughMarkersIsExactOnEverySharedMotion) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  for (const MotionSource& s : test::data_subset(discover_motions({test::shared_data_dir()}).sources)) {
    const Motion m = load_motion(s, {}, cache);
    const codec::MarkerLayout layout(m.skeleton, 8.0);
    ForwardKinematics fk(*m.skeleton);
    std::vector<Eigen::Vector3d> markers(layout.marker_count());
    std::vector<double> decoded(m.channel_count()), previous(m.channel_count());
    Pose pose, check;
    double worst = 0;
    for (int f = 0; f < m.frame_count; f += 3) {
      fk.compute(m.frame(f), pose);
      layout.markers_from_pose(pose, markers.data());
      layout.channels_from_markers(markers.data(), decoded.data(), f > 0 ? previous.data() : nullptr);
      previous = decoded;
      fk.compute(decoded.data(), check);
      for (int k = 0; k < fk.bone_count(); ++k) worst = std::max(worst, (check.position[k] - pose.position[k]).norm());
    }
    EXPECT_LT(worst, 1e-6) << s.name;
  }
}

TEST(Markers, PositionFitKeepsNoisyMarkerErrorsFromGrowingAlongChains) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  MotionSource source{"05_02", test::shared_data_dir() + "/cmu/05/05_02.amc",
                      test::shared_data_dir() + "/cmu/05/05.asf", MotionFormat::Amc};
  const Motion m = load_motion(source, {}, cache);
  const codec::MarkerLayout layout(m.skeleton, 8.0);
  ForwardKinematics fk(*m.skeleton);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.1);  // 1 mm per coordinate
  std::vector<Eigen::Vector3d> markers(layout.marker_count());
  std::vector<double> decoded(m.channel_count());
  Pose pose, check;
  double squared = 0;
  long count = 0;
  for (int f = 0; f < m.frame_count; f += 5) {
    fk.compute(m.frame(f), pose);
    layout.markers_from_pose(pose, markers.data());
    for (auto& p : markers) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    layout.channels_from_markers(markers.data(), decoded.data());
    fk.compute(decoded.data(), check);
    for (int k = 0; k < fk.bone_count(); ++k) {
      squared += (check.position[k] - pose.position[k]).squaredNorm();
      ++count;
    }
  }
  // Marker noise of RMS 0.17 mm per point: joints stay at that order, not the sum over a
  // chain of lever × rotation error (which is several times larger at the hands).
  const double rms = std::sqrt(squared / count);
  EXPECT_LT(rms, 0.35) << rms;
}
