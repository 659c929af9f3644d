// ForwardKinematics::compute_lanes (src/mocap/fk_lanes.cpp) promises each lane compute()'s
// bits, since the encoder's markers, errors and fix-ups read it: held on every SIMD target
// forced in turn, on real CMU motions of both formats (shared data), every exporter layout
// the suite knows (BVH position channels below the root, ASF bones that translate and stretch),
// random valid skeletons, and frames of special values (signed zeros, whole quarter turns,
// angles of thousands of degrees).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "layout_motions.hpp"
#include "mocap/fk.hpp"
#include "mocap/motion_io.hpp"
#include "mocap/simd_target.hpp"
#include "test_support.hpp"

using namespace mocapz;

namespace {

template <class M>
int differences(const M& a, const M& b) {
  int n = 0;
  for (int i = 0; i < a.size(); ++i) n += std::memcmp(a.data() + i, b.data() + i, sizeof(double)) != 0;
  return n;
}

// Every frame of `values` through the lanes (through FramePoses, so in batches of kLanes and a
// short last batch) on every target, against compute() and local(); adds the frames to `checked`.
void expect_lanes_agree(const std::string& name, const Skeleton& skeleton, const std::vector<double>& values,
                        long long& checked) {
  const ForwardKinematics fk(skeleton);
  const int channels = skeleton.channel_count();
  const int frames = channels == 0 ? 0 : static_cast<int>(values.size()) / channels;
  for (const SimdTarget target : available_simd_targets()) {
    const ForcedSimdTarget forced(target);
    FramePoses poses(fk, values.data(), frames, channels, true);
    for (int f = 0; f < frames; ++f) {
      const double* frame = values.data() + static_cast<std::size_t>(f) * channels;
      Pose expected;
      fk.compute(frame, expected);
      const ForwardKinematics::Placed& got = poses.at(f);
      ASSERT_EQ(got.pose.rotation.size(), expected.rotation.size());
      ASSERT_EQ(got.pose.position.size(), expected.position.size());
      ASSERT_EQ(got.locals.size(), expected.rotation.size());
      int wrong = 0;
      for (std::size_t k = 0; k < expected.rotation.size(); ++k) {
        wrong += differences(got.pose.rotation[k], expected.rotation[k]);
        ForwardKinematics::Local local;
        fk.local(static_cast<int>(k), frame, local);
        wrong += differences(got.locals[k].rotation, local.rotation) + differences(got.locals[k].translation, local.translation);
        wrong += std::memcmp(&got.locals[k].stretch, &local.stretch, sizeof(double)) != 0;
      }
      for (std::size_t p = 0; p < expected.position.size(); ++p) wrong += differences(got.pose.position[p], expected.position[p]);
      ASSERT_EQ(wrong, 0) << name << " frame " << f << " on " << simd_target_name(target) << ": values differ";
    }
  }
  checked += frames;
}

}  // namespace

TEST(FkLanes, EveryTargetGivesTheScalarBitsOnTheSharedMotions) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const Discovery found = discover_motions({test::shared_data_dir()});
  SkeletonCache cache;
  long long frames = 0;
  int amc = 0, bvh = 0;
  // Every fourth motion (both formats, every subject's skeleton sampled) keeps the test short.
  for (std::size_t i = 0; i < found.sources.size(); i += 4 * test::kDataStride) {
    const Motion m = load_motion(found.sources[i], {}, cache);
    expect_lanes_agree(found.sources[i].name, *m.skeleton, m.values, frames);
    (found.sources[i].format == MotionFormat::Amc ? amc : bvh)++;
  }
  EXPECT_GT(amc, 0);
  EXPECT_GT(bvh, 0);
  EXPECT_GT(frames, 1000);
}

TEST(FkLanes, EveryTargetGivesTheScalarBitsOnEveryExportersLayout) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  long long frames = 0;
  const int tried = test::for_each_layout_motion(
      [&](const std::string& name, const Motion& m) { expect_lanes_agree(name, *m.skeleton, m.values, frames); });
  EXPECT_GT(tried, 10);
  EXPECT_GT(frames, 1000);
}

TEST(FkLanes, EveryTargetGivesTheScalarBitsOnRandomSkeletonsAndSpecialValues) {
  std::mt19937_64 rng(5);
  const double specials[] = {0.0, -0.0, 90.0, -90.0, 180.0, -180.0, 270.0, 360.0, 45.0, 1e-300, -1e-300, 5000.25, -7200.0, 1e6};
  int motions = 0;
  long long frames = 0;
  test::for_each_random_motion(20, [&](const std::string& name, const Motion& m) {
    expect_lanes_agree(name, *m.skeleton, m.values, frames);
    // The same skeleton with special values in every channel (a length too: these are finite).
    std::vector<double> odd(m.values.size());
    std::uniform_int_distribution<std::size_t> pick(0, std::size(specials) - 1);
    for (double& v : odd) v = specials[pick(rng)];
    expect_lanes_agree(name + " (special values)", *m.skeleton, odd, frames);
    ++motions;
  });
  EXPECT_EQ(motions, 40);
}
