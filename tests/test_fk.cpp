// Forward kinematics on hand-built skeletons whose poses are computed by hand.
#include <gtest/gtest.h>

#include "mocap/channel_solver.hpp"
#include "mocap/fk.hpp"

using namespace mocapz;

namespace {
Bone asf_bone(const char* name, int parent, Eigen::Vector3d dir, double len, Eigen::Vector3d axis,
              std::vector<Channel> dofs) {
  Bone b;
  b.name = name;
  b.parent = parent;
  b.direction = dir;
  b.length = len;
  b.axis_deg = axis;
  b.dofs = std::move(dofs);
  return b;
}

Skeleton three_bone_asf() {
  Skeleton s;
  s.format = SkeletonFormat::Asf;
  s.cm_per_unit = 1.0;
  s.bones.push_back(asf_bone("root", -1, {0, 0, 0}, 0, {0, 0, 0},
                             {Channel::Tx, Channel::Ty, Channel::Tz, Channel::Rx, Channel::Ry, Channel::Rz}));
  s.bones.push_back(asf_bone("a", 0, {1, 0, 0}, 2, {0, 0, 0}, {Channel::Rz}));
  s.bones.push_back(asf_bone("b", 1, {1, 0, 0}, 1, {0, 0, 90}, {Channel::Rx}));  // C = Rz(90)
  s.bones.push_back(asf_bone("c", 2, {0, 1, 0}, 3, {0, 0, 0}, {}));
  return s;
}
}  // namespace

TEST(Fk, AsfThreeBoneHandComputed) {
  const Skeleton s = three_bone_asf();
  const double frame[] = {1, 2, 3, 0, 0, 0, /*a rz*/ 90, /*b rx*/ 90};
  Pose pose;
  ForwardKinematics(s).compute(frame, pose);
  EXPECT_TRUE(pose.position[0].isApprox(Eigen::Vector3d(1, 2, 3), 1e-12));
  // G_a = Rz(90): end_a = root + 2·y.
  EXPECT_TRUE(pose.position[1].isApprox(Eigen::Vector3d(1, 4, 3), 1e-12));
  // G_b = Rz(90)·(C·Rx(90)·C⁻¹) = Rz(90)·Ry(90): x → (0,0,-1).
  EXPECT_TRUE(pose.position[2].isApprox(Eigen::Vector3d(1, 4, 2), 1e-12)) << pose.position[2].transpose();
  // c has no dof: G_c = G_b, y → (-1,0,0).
  EXPECT_TRUE(pose.position[3].isApprox(Eigen::Vector3d(-2, 4, 2), 1e-12)) << pose.position[3].transpose();
}

TEST(Fk, AsfUnitsScaleToCentimetres) {
  Skeleton s = three_bone_asf();
  s.cm_per_unit = 2.54 / 0.45;
  const double frame[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  Pose pose;
  ForwardKinematics(s).compute(frame, pose);
  EXPECT_NEAR(pose.position[1].x(), 2 * 5.644444444, 1e-6);
}

TEST(Fk, AsfRootRotationUsesItsAxisAndDofOrder) {
  Skeleton s = three_bone_asf();
  // Root dofs rx then rz applied about fixed axes: M = Rz·Rx.
  const double frame[] = {0, 0, 0, 90, 0, 90, 0, 0};
  Pose pose;
  ForwardKinematics(s).compute(frame, pose);
  // a's end: 2·Rz(90)·Rx(90)·x = 2·Rz(90)·x = (0,2,0).
  EXPECT_TRUE(pose.position[1].isApprox(Eigen::Vector3d(0, 2, 0), 1e-12)) << pose.position[1].transpose();
}

TEST(Fk, BvhTwoJointAndEndSiteHandComputed) {
  Skeleton s;
  s.format = SkeletonFormat::Bvh;
  Bone root;
  root.name = "hip";
  root.dofs = {Channel::Tx, Channel::Ty, Channel::Tz, Channel::Rz, Channel::Rx, Channel::Ry};
  Bone a;
  a.name = "a";
  a.parent = 0;
  a.offset = {0, 1, 0};
  a.dofs = {Channel::Rz};
  Bone end;
  end.name = "a_End";
  end.parent = 1;
  end.offset = {2, 0, 0};
  end.end_site = true;
  s.bones = {root, a, end};
  Pose pose;
  const double f1[] = {1, 2, 3, 90, 0, 0, 90};
  ForwardKinematics(s).compute(f1, pose);
  EXPECT_TRUE(pose.position[1].isApprox(Eigen::Vector3d(0, 2, 3), 1e-12));
  EXPECT_TRUE(pose.position[2].isApprox(Eigen::Vector3d(-2, 2, 3), 1e-12)) << pose.position[2].transpose();
  // Listed order Z then X about current axes: W = Rz(90)·Rx(90) takes y to z.
  const double f2[] = {1, 2, 3, 90, 90, 0, 0};
  ForwardKinematics(s).compute(f2, pose);
  EXPECT_TRUE(pose.position[1].isApprox(Eigen::Vector3d(1, 2, 4), 1e-12)) << pose.position[1].transpose();
}

TEST(Fk, ChannelSolverInvertsForwardKinematics) {
  const Skeleton s = three_bone_asf();
  const double frame[] = {4, -2, 7, 10, -20, 30, 45, -60};
  Pose pose;
  ForwardKinematics(s).compute(frame, pose);
  double solved[8];
  ChannelSolver(s).solve(pose, solved);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(solved[i], frame[i], 1e-9) << i;
}
