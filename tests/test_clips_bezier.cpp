// Clips and the cubic Bezier fit, on synthetic cubics and on real CMU marker trajectories.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "codec/bezier.hpp"
#include "codec/clips.hpp"
#include "mocap/error.hpp"
#include "mocap/fk.hpp"
#include "mocap/motion_io.hpp"
#include "test_support.hpp"

using namespace mocapz;
using namespace mocapz::codec;

TEST(Bezier, FitIsExactOnCubicTrajectories) {
  for (int frames : {4, 8, 9, 16, 33}) {
    const BezierFit fit(frames);
    Eigen::MatrixXd x(frames, 5);
    for (int i = 0; i < frames; ++i) {
      const double t = double(i) / (frames - 1);
      for (int c = 0; c < 5; ++c) x(i, c) = 3.0 - 2.0 * c * t + 0.5 * t * t - (c + 1) * 4.0 * t * t * t;
    }
    const Eigen::MatrixXd control = fit.fit(x);
    EXPECT_LT((fit.evaluate(control) - x).cwiseAbs().maxCoeff(), 1e-10) << frames;
    // A Bezier passes through its end control points.
    EXPECT_LT((control.row(0) - x.row(0)).norm(), 1e-10);
    EXPECT_LT((control.row(3) - x.row(frames - 1)).norm(), 1e-10);
  }
}

TEST(Bezier, FitIsTheLeastSquaresSolution) {
  const BezierFit fit(8);
  Eigen::MatrixXd x = Eigen::MatrixXd::Random(8, 3);
  const Eigen::MatrixXd control = fit.fit(x);
  const Eigen::MatrixXd residual = x - fit.evaluate(control);
  // Normal equations: the residual is orthogonal to every basis column.
  EXPECT_LT((fit.basis().transpose() * residual).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_THROW(BezierFit(3), ContractViolation);
}

TEST(Clips, CountsShareBoundariesAndPadTheLastClip) {
  EXPECT_EQ(clip_count(1, 8), 1);
  EXPECT_EQ(clip_count(8, 8), 1);
  EXPECT_EQ(clip_count(9, 8), 2);
  EXPECT_EQ(clip_count(15, 8), 2);
  EXPECT_EQ(clip_count(16, 8), 3);
  EXPECT_EQ(clip_first_frame(2, 8), 14);
  // Every frame is covered by some clip.
  for (int frames = 1; frames < 60; ++frames) {
    const int c = clip_count(frames, 8);
    EXPECT_GE(clip_first_frame(c - 1, 8) + 7, frames - 1);
    EXPECT_LT(clip_first_frame(c - 1, 8), std::max(1, frames));
  }
}

TEST(Clips, AnchorFrameRoundTrips) {
  const ClipAnchor a{12.5, -40.0, 137.0};
  const Eigen::Vector3d p(3, 90, -7);
  EXPECT_LT((from_anchor(a, to_anchor(a, p)) - p).norm(), 1e-12);
  // Facing +z means yaw 0; turning the root by 90° about y gives yaw 90.
  EXPECT_NEAR(anchor_of({0, 0, 0}, yaw_rotation(90)).yaw_deg, 90.0, 1e-12);
}

TEST(Clips, RealMotionIsHeadingInvariantAndWellFitByBezier) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  SkeletonCache cache;
  MotionSource source{"07_01", test::shared_data_dir() + "/cmu/07/07_01.amc",
                      test::shared_data_dir() + "/cmu/07/07.asf", MotionFormat::Amc};
  const Motion m = load_motion(source, {}, cache);
  const MarkerLayout layout(m.skeleton, 8.0);
  const int markers = layout.marker_count();
  const std::vector<Eigen::Vector3d> world = motion_markers(m, layout);
  // The same walk turned by 70° and moved 3 m: the same clips.
  const Eigen::Matrix3d turn = yaw_rotation(70);
  const Eigen::Vector3d shift(300, 0, -120);
  std::vector<Eigen::Vector3d> moved(world.size());
  for (std::size_t i = 0; i < world.size(); ++i) moved[i] = turn * world[i] + shift;

  ForwardKinematics fk(*m.skeleton);
  Pose pose;
  const BezierFit fit(8);
  double squared = 0, worst = 0;
  long count = 0;
  const int clips = clip_count(m.frame_count, 8);
  for (int c = 0; c < clips; ++c) {
    fk.compute(m.frame(clip_first_frame(c, 8)), pose);
    const ClipAnchor a = anchor_of(pose.position[0], pose.rotation[0]);
    const ClipAnchor b = anchor_of(turn * pose.position[0] + shift, turn * pose.rotation[0]);
    const std::size_t first = std::size_t(clip_first_frame(c, 8)) * markers;
    const int frames = m.frame_count - clip_first_frame(c, 8);
    const Eigen::MatrixXd x = clip_samples(world.data() + first, markers, frames, 8, a);
    const Eigen::MatrixXd y = clip_samples(moved.data() + first, markers, frames, 8, b);
    ASSERT_LT((x - y).cwiseAbs().maxCoeff(), 1e-9) << "clip " << c;
    // The root starts at the anchor, facing +z.
    EXPECT_NEAR(x(0, 0), 0.0, 1e-9);
    EXPECT_NEAR(x(0, 2), 0.0, 1e-9);
    const Eigen::MatrixXd residual = fit.evaluate(fit.fit(x)) - x;
    for (int i = 0; i < residual.rows(); ++i)
      for (int mk = 0; mk < markers; ++mk) {
        const double e = residual.block<1, 3>(i, 3 * mk).norm();
        squared += e * e;
        worst = std::max(worst, e);
        ++count;
      }
  }
  const double rms = std::sqrt(squared / count);
  // A walk at 120 fps is smooth over 8 frames: a cubic follows it to a fraction of a mm.
  EXPECT_LT(rms, 0.1) << "Bezier RMS " << rms << " cm";
  // The worst samples are toes and fingers (capture jitter): the fix-up stage handles them.
  EXPECT_LT(worst, 4.0) << "Bezier max " << worst << " cm";
  std::printf("07_01 Bezier fit at 8 frames: RMS %.4f cm, max %.3f cm\n", rms, worst);
  EXPECT_GT(rms, 0.0);
}
