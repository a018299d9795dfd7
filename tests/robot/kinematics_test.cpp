#include "robot/kinematics.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace palpa::estimation {
namespace {

TEST(EstimationKinematics, StraightUpAtZero) {
  const Pose p = flange_pose(JointVector::Zero());
  EXPECT_NEAR(p.position.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.position.y(), 0.0, 1e-12);
  EXPECT_NEAR(p.position.z(), 1.266, 1e-12);
  EXPECT_TRUE(p.rotation.isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(EstimationKinematics, JointAxesFollowKukaDirections) {
  const auto axes = rotation_jacobian(JointVector::Zero());
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ(), y = Eigen::Vector3d::UnitY();
  for (int i : {0, 2, 4, 6}) {
    EXPECT_TRUE(axes.col(i).isApprox(z, 1e-12)) << i;
  }
  EXPECT_TRUE(axes.col(1).isApprox(y, 1e-12));
  EXPECT_TRUE(axes.col(5).isApprox(y, 1e-12));
  EXPECT_TRUE(axes.col(3).isApprox(-y, 1e-12));
}

TEST(EstimationKinematics, BendingJoint2TiltsTheArmTowardsX) {
  JointVector q = JointVector::Zero();
  q(1) = std::numbers::pi / 2;  // J2 about +y: the upper arm falls towards +x
  const Pose p = flange_pose(q);
  EXPECT_NEAR(p.position.z(), 0.340, 1e-9);
  EXPECT_NEAR(p.position.x(), 0.926, 1e-9);
}

TEST(EstimationKinematics, JointLimits) {
  JointVector q = JointVector::Zero();
  EXPECT_TRUE(within_joint_limits(q));
  q(6) = 174.0 * std::numbers::pi / 180.0;
  EXPECT_TRUE(within_joint_limits(q));
  q(1) = 121.0 * std::numbers::pi / 180.0;
  EXPECT_FALSE(within_joint_limits(q));
  q(1) = std::nan("");
  EXPECT_FALSE(within_joint_limits(q));
}

TEST(EstimationKinematics, ShippedTraceRotationsMatchForwardKinematics) {
  // denkmit_m start pose: q = [0, 0.6, 0, -1.2, 0, 1.34159, 0], R_f_g and R from the trace.
  JointVector q;
  q << 0, 0.6, 0, -1.2, 0, 1.34159, 0;
  Eigen::Matrix3d r_f_g;
  r_f_g << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Matrix3d expected;
  expected << 0, 0, -1, -1, 0, 0, 0, 1, 0;
  EXPECT_TRUE(grasp_rotation(q, r_f_g).isApprox(expected, 1e-4)) << grasp_rotation(q, r_f_g);
}

}  // namespace
}  // namespace palpa::estimation
