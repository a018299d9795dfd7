#include "robot/kinematics.hpp"

#include <cmath>
#include <numbers>

namespace palpa::estimation {
namespace {

struct DhRow {
  double d;
  double alpha;
};

// physics.md §6: a_i = 0 and no θ offsets.
constexpr std::array<DhRow, kJointCount> kDh{{{0.340, -std::numbers::pi / 2},
                                              {0.0, std::numbers::pi / 2},
                                              {0.400, std::numbers::pi / 2},
                                              {0.0, -std::numbers::pi / 2},
                                              {0.400, -std::numbers::pi / 2},
                                              {0.0, std::numbers::pi / 2},
                                              {0.126, 0.0}}};

// Standard DH: T = Rz(θ) · Tz(d) · Rx(α) (a = 0).
Eigen::Isometry3d dh_transform(double theta, const DhRow& row) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
  t.translate(Eigen::Vector3d(0.0, 0.0, row.d));
  t.rotate(Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX()));
  return t;
}

}  // namespace

JointVector joint_limits() {
  JointVector limits;
  for (int i = 0; i < kJointCount; ++i) {
    limits(i) = kJointLimitDeg[static_cast<std::size_t>(i)] * std::numbers::pi / 180.0;
  }
  return limits;
}

bool within_joint_limits(const JointVector& q, double margin) {
  const JointVector limits = joint_limits();
  for (int i = 0; i < kJointCount; ++i) {
    if (!std::isfinite(q(i)) || std::abs(q(i)) > limits(i) - margin) {
      return false;
    }
  }
  return true;
}

Pose flange_pose(const JointVector& q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kJointCount; ++i) {
    t = t * dh_transform(q(i), kDh[static_cast<std::size_t>(i)]);
  }
  return Pose{t.linear(), t.translation()};
}

Eigen::Matrix3d grasp_rotation(const JointVector& q, const Eigen::Matrix3d& rotation_flange_grasp) {
  return flange_pose(q).rotation * rotation_flange_grasp;
}

Eigen::Matrix<double, 3, kJointCount> rotation_jacobian(const JointVector& q) {
  Eigen::Matrix<double, 3, kJointCount> jacobian;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kJointCount; ++i) {
    jacobian.col(i) = t.linear().col(2);  // joint i turns about the z axis of frame i-1
    t = t * dh_transform(q(i), kDh[static_cast<std::size_t>(i)]);
  }
  return jacobian;
}

Eigen::Matrix<double, 6, kJointCount> flange_jacobian(const JointVector& q,
                                                      const Eigen::Vector3d& point_in_flange) {
  std::array<Eigen::Isometry3d, kJointCount> frames;  // frame i-1 of joint i
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kJointCount; ++i) {
    frames[static_cast<std::size_t>(i)] = t;
    t = t * dh_transform(q(i), kDh[static_cast<std::size_t>(i)]);
  }
  const Eigen::Vector3d point = t * point_in_flange;
  Eigen::Matrix<double, 6, kJointCount> jacobian;
  for (int i = 0; i < kJointCount; ++i) {
    const Eigen::Isometry3d& f = frames[static_cast<std::size_t>(i)];
    const Eigen::Vector3d axis = f.linear().col(2);
    jacobian.block<3, 1>(0, i) = axis.cross(point - f.translation());
    jacobian.block<3, 1>(3, i) = axis;
  }
  return jacobian;
}

}  // namespace palpa::estimation
