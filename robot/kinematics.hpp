// KUKA LBR iiwa 7 R800 forward kinematics (physics.md §6) and the tool transform to the grasp
// frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

namespace palpa::estimation {

inline constexpr int kJointCount = 7;
using JointVector = Eigen::Matrix<double, kJointCount, 1>;

// Joint limits of the iiwa 7 R800, symmetric: ±170, ±120, ±170, ±120, ±170, ±120, ±175 degrees.
inline constexpr std::array<double, kJointCount> kJointLimitDeg{170.0, 120.0, 170.0, 120.0,
                                                                170.0, 120.0, 175.0};
JointVector joint_limits();  // rad

// Rated joint speeds of the iiwa 7 R800, deg/s: 98, 98, 100, 130, 140, 180, 180 (KUKA, "LBR iiwa
// specification", axis data of the LBR iiwa 7 R800). limits.joint_speed_limit stays at or below
// them.
inline constexpr std::array<double, kJointCount> kRatedJointSpeedDegPerS{98.0,  98.0,  100.0, 130.0,
                                                                         140.0, 180.0, 180.0};

// True when every |q_i| <= limit_i - margin (margin in rad); false for a non-finite joint.
bool within_joint_limits(const JointVector& q, double margin = 0.0);

struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // R_b→f: columns are flange axes in base
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // flange origin in the base frame, m
};

// Flange pose in the base frame from the standard DH table of physics.md §6.
Pose flange_pose(const JointVector& q);

// R_b→g = R_b→f(q) · R_f→g.
Eigen::Matrix3d grasp_rotation(const JointVector& q, const Eigen::Matrix3d& rotation_flange_grasp);

// Geometric Jacobian of the flange rotation: column i is joint i's axis in the base frame.
Eigen::Matrix<double, 3, kJointCount> rotation_jacobian(const JointVector& q);

// Geometric Jacobian of the flange: rows 0-2 the linear velocity of the point `point_in_flange`
// (flange frame; zero: the flange origin), rows 3-5 the angular velocity, both in the base frame.
Eigen::Matrix<double, 6, kJointCount> flange_jacobian(
    const JointVector& q, const Eigen::Vector3d& point_in_flange = Eigen::Vector3d::Zero());

}  // namespace palpa::estimation
