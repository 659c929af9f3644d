#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <random>

#include "mocap/rotation.hpp"
#include "test_support.hpp"

using namespace mocapz;

TEST(Rotation, AxisRotationsAreRightHanded) {
  const Eigen::Vector3d x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  EXPECT_TRUE((axis_rotation(2, 90) * x).isApprox(y, 1e-12));
  EXPECT_TRUE((axis_rotation(0, 90) * y).isApprox(z, 1e-12));
  EXPECT_TRUE((axis_rotation(1, 90) * z).isApprox(x, 1e-12));
}

TEST(Rotation, ThreeAxisRoundTripForEveryOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-179, 179), middle(-89, 89);
  const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& order : orders) {
    for (int trial = 0; trial < 200; ++trial) {
      const double in[3] = {angle(rng), middle(rng), angle(rng)};
      const Eigen::Matrix3d R = euler_to_matrix(order, in);
      double out[3];
      matrix_to_euler(R, order, out);
      for (int q = 0; q < 3; ++q) EXPECT_NEAR(out[q], in[q], 1e-8) << "order " << order[0] << order[1] << order[2];
    }
  }
}

TEST(Rotation, HintKeepsTracksContinuous) {
  const int order[3] = {2, 1, 0};
  const double in[3] = {170, 10, -175};
  const double hint[3] = {-185, 12, 180};  // the same rotation, one turn away on two axes
  double out[3];
  matrix_to_euler(euler_to_matrix(order, in), order, out, hint);
  EXPECT_NEAR(out[0], 170 - 360, 1e-8);
  EXPECT_NEAR(out[1], 10, 1e-8);
  EXPECT_NEAR(out[2], -175 + 360, 1e-8);
}

TEST(Rotation, GimbalLockStillReproducesTheMatrix) {
  const int order[3] = {0, 1, 2};
  const double in[3] = {30, 90, 40};
  const Eigen::Matrix3d R = euler_to_matrix(order, in);
  double out[3];
  matrix_to_euler(R, order, out);
  EXPECT_TRUE(euler_to_matrix(order, out).isApprox(R, 1e-9));
}

TEST(Rotation, OneAndTwoAxisProjectionsAreExactOnTheirOwnForm) {
  const int one[1] = {0};
  const double a[1] = {-63.5};
  double out1[1];
  matrix_to_euler(euler_to_matrix(one, a), one, out1);
  EXPECT_NEAR(out1[0], a[0], 1e-9);

  const int two[2] = {2, 0};  // ASF `rx rz` in matrix order
  const double b[2] = {41.0, -77.0};
  double out2[2];
  matrix_to_euler(euler_to_matrix(two, b), two, out2);
  EXPECT_NEAR(out2[0], b[0], 1e-7);
  EXPECT_NEAR(out2[1], b[1], 1e-7);
}

TEST(Rotation, TwoAxisProjectionIsTheClosest) {
  // A rotation with a small component on the missing axis: the projection must be at least
  // as close (Frobenius) as the naive "drop the third angle" answer.
  const int three[3] = {2, 0, 1};
  const double in[3] = {25, -40, 8};
  const Eigen::Matrix3d R = euler_to_matrix(three, in);
  const int two[2] = {2, 0};
  double out[2];
  matrix_to_euler(R, two, out);
  const double naive[2] = {in[0], in[1]};
  EXPECT_LE((euler_to_matrix(two, out) - R).norm(), (euler_to_matrix(two, naive) - R).norm() + 1e-12);
}

TEST(Rotation, AsfOrderIsReversedIntoMatrixOrder) {
  EXPECT_EQ(asf_axis_order_to_matrix_axes("XYZ"), (std::vector<int>{2, 1, 0}));
  EXPECT_EQ(asf_axis_order_to_matrix_axes("zyx"), (std::vector<int>{0, 1, 2}));
}

TEST(Rotation, NearestRotationMatchesTheSvdAnswer) {
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    Eigen::Matrix3d m;
    for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = g(rng);
    if (trial % 2) m = euler_to_matrix(std::vector<int>{2, 1, 0}, std::vector<double>{10.0 * trial, 20, -30}) * 5.0 + 0.3 * m;
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
    fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
    const Eigen::Matrix3d expected = svd.matrixU() * fix * svd.matrixV().transpose();
    const Eigen::Matrix3d r = nearest_rotation(m);
    EXPECT_LT((r - expected).norm(), 1e-9) << trial;
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  }
}

TEST(Rotation, RefineRotationFromANearbyStartFindsTheNearestRotation) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  int refined = 0;
  for (int trial = 0; trial < 500; ++trial) {
    Eigen::Matrix3d noise;
    for (int i = 0; i < 9; ++i) noise(i / 3, i % 3) = g(rng);
    // A bone-like cross-covariance: a rotation times an anisotropic positive scale, plus noise.
    const Eigen::Matrix3d truth = euler_to_matrix(std::vector<int>{2, 1, 0}, std::vector<double>{7.0 * trial, 40, -30});
    const Eigen::Matrix3d m = truth * Eigen::Vector3d(900, 144, 20).asDiagonal() + 5.0 * noise;
    const Eigen::Matrix3d expected = nearest_rotation(m);
    // Starts a few degrees away (what the previous frame gives).
    const Eigen::Matrix3d nudge = euler_to_matrix(std::vector<int>{0, 1, 2}, std::vector<double>{3.0 * g(rng), 3.0 * g(rng), 3.0 * g(rng)});
    Eigen::Quaterniond q(expected * nudge);
    ASSERT_TRUE(refine_rotation(m, q)) << trial;
    const Eigen::Matrix3d r = q.toRotationMatrix();
    EXPECT_LT((r - expected).norm(), 1e-6) << trial;  // the documented bound (steps < 1e-3 rad)
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    ++refined;
  }
  EXPECT_EQ(refined, 500);
}

TEST(Rotation, RefineRotationRefusesAStartOnTheFarSide) {
  // Half a turn away the quadratic model is not a maximum: the caller must fall back.
  const Eigen::Matrix3d m = Eigen::Vector3d(900, 144, 20).asDiagonal();
  Eigen::Quaterniond q(Eigen::AngleAxisd(3.0, Eigen::Vector3d(0.6, 0.8, 0.0)));
  EXPECT_FALSE(refine_rotation(m, q));
}

TEST(Rotation, TwoAxisProjectionBeatsAGridSearchForEveryAxisPair) {
  // Random rotations up to 40° off the two-axis form: the answer is at least as close as the
  // best point of a 0.5° grid over both angles (so it is the global minimiser, to the grid).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-170, 170), off(-40, 40);
  for (int trial = 0; trial < 60; trial += static_cast<int>(test::kDataStride) == 1 ? 1 : 5) {  // every pair either way
    const int i = trial % 3, j = (i + 1 + (trial / 3) % 2) % 3, k = 3 - i - j;
    const int three[3] = {i, j, k};
    const double in[3] = {angle(rng), 0.5 * angle(rng), off(rng)};
    const Eigen::Matrix3d R = euler_to_matrix(three, in);
    const int two[2] = {i, j};
    double out[2];
    matrix_to_euler(R, two, out);
    const double ours = (euler_to_matrix(two, out) - R).norm();
    double best = 1e9;
    for (double a = -180; a < 180; a += 0.5)
      for (double b = -180; b < 180; b += 0.5) {
        const double ab[2] = {a, b};
        best = std::min(best, (euler_to_matrix(two, ab) - R).norm());
      }
    EXPECT_LE(ours, best + 1e-12) << "axes " << i << j << " trial " << trial;
  }
}
