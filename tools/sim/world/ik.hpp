// Joint positions for a wanted grasp pose: damped least squares on the iiwa's forward kinematics
// with the tool transform (physics.md §6). The trace recorder and the tests use it to put the grasp
// frame where an exploration would; the daemon has its own motion planning.
#pragma once

#include <Eigen/Core>

#include <optional>

#include "robot/kinematics.hpp"

namespace palpa::sim {

struct GraspPose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // R_b→g
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // grasp origin, base frame
};

GraspPose grasp_pose(const estimation::JointVector& q, const Eigen::Matrix3d& rotation_flange_grasp,
                     const Eigen::Vector3d& position_flange_grasp);

// Starts from `seed` (the current joints) and iterates; nullopt when it does not converge to within
// 1e-6 m and 1e-6 rad inside the joint limits.
std::optional<estimation::JointVector> solve_grasp_ik(const GraspPose& target,
                                                      const estimation::JointVector& seed,
                                                      const Eigen::Matrix3d& rotation_flange_grasp,
                                                      const Eigen::Vector3d& position_flange_grasp);

}  // namespace palpa::sim
