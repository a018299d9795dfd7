#include "tools/sim/world/ik.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace palpa::sim {

GraspPose grasp_pose(const estimation::JointVector& q, const Eigen::Matrix3d& rotation_flange_grasp,
                     const Eigen::Vector3d& position_flange_grasp) {
  const auto flange = estimation::flange_pose(q);
  return {flange.rotation * rotation_flange_grasp,
          flange.position + flange.rotation * position_flange_grasp};
}

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

Vector6d pose_error(const GraspPose& target, const GraspPose& now) {
  Vector6d e;
  e.head<3>() = target.position - now.position;
  const Eigen::AngleAxisd rot(target.rotation * now.rotation.transpose());
  e.tail<3>() = rot.angle() * rot.axis();
  return e;
}

}  // namespace

std::optional<estimation::JointVector> solve_grasp_ik(
    const GraspPose& target, const estimation::JointVector& seed,
    const Eigen::Matrix3d& rotation_flange_grasp, const Eigen::Vector3d& position_flange_grasp) {
  estimation::JointVector q = seed;
  constexpr double kStep = 1e-7;
  constexpr double kDamping = 1e-4;
  for (int iteration = 0; iteration < 200; ++iteration) {
    const GraspPose now = grasp_pose(q, rotation_flange_grasp, position_flange_grasp);
    const Vector6d e = pose_error(target, now);
    if (e.head<3>().norm() < 1e-6 && e.tail<3>().norm() < 1e-6) {
      return estimation::within_joint_limits(q) ? std::optional(q) : std::nullopt;
    }
    Eigen::Matrix<double, 6, estimation::kJointCount> jacobian;
    for (int j = 0; j < estimation::kJointCount; ++j) {
      estimation::JointVector dq = q;
      dq(j) += kStep;
      jacobian.col(j) =
          pose_error(grasp_pose(dq, rotation_flange_grasp, position_flange_grasp), now) / kStep;
    }
    const Eigen::Matrix<double, 6, 6> jjt =
        jacobian * jacobian.transpose() + kDamping * Eigen::Matrix<double, 6, 6>::Identity();
    q += jacobian.transpose() * jjt.ldlt().solve(e);
  }
  return std::nullopt;
}

}  // namespace palpa::sim
