#include "daemon/explorer/motion.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace palpa::daemon::explorer {
namespace {

// Minimum-jerk position profile and its peak speed factor (at s = 0.5: 15/8).
constexpr double kSmoothPeak = 1.875;

double profile_position(Profile profile, double s) noexcept {
  s = std::clamp(s, 0.0, 1.0);
  if (profile == Profile::kLinear) {
    return s;
  }
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

Eigen::Matrix<double, 6, 1> pose_error(const estimation::Pose& target,
                                       const estimation::Pose& now) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = target.position - now.position;
  const Eigen::AngleAxisd aa(target.rotation * now.rotation.transpose());
  e.tail<3>() = aa.angle() * aa.axis();
  return e;
}

}  // namespace

JointVector JointMotion::at(double t) const noexcept {
  if (!(duration > 0.0)) {
    return to;
  }
  const double s = profile_position(profile, (t - t0) / duration);
  return from + s * (to - from);
}

double JointMotion::peak_speed() const noexcept {
  if (!(duration > 0.0)) {
    return 0.0;
  }
  const double factor = profile == Profile::kLinear ? 1.0 : kSmoothPeak;
  return factor * (to - from).cwiseAbs().maxCoeff() / duration;
}

JointMotion plan_joint_motion(const JointVector& from, const JointVector& to, double t0,
                              double speed_limit, Profile profile) noexcept {
  JointMotion m;
  m.from = from;
  m.to = to;
  m.t0 = t0;
  m.profile = profile;
  const double factor = profile == Profile::kLinear ? 1.0 : kSmoothPeak;
  const double largest = (to - from).cwiseAbs().maxCoeff();
  m.duration = speed_limit > 0.0 ? factor * largest / speed_limit : 0.0;
  return m;
}

std::optional<JointVector> translate_flange(const JointVector& seed,
                                            const Eigen::Vector3d& translation,
                                            double joint_margin) {
  const estimation::Pose start = estimation::flange_pose(seed);
  estimation::Pose target = start;
  target.position += translation;
  JointVector q = seed;
  constexpr double kDelta = 1e-7;
  constexpr double kDamping = 1e-4;
  for (int it = 0; it < 200; ++it) {
    const Eigen::Matrix<double, 6, 1> e = pose_error(target, estimation::flange_pose(q));
    if (e.head<3>().norm() < 1e-7 && e.tail<3>().norm() < 1e-7) {
      if (!estimation::within_joint_limits(q, joint_margin)) {
        return std::nullopt;
      }
      return q;
    }
    Eigen::Matrix<double, 6, estimation::kJointCount> jac;
    for (int j = 0; j < estimation::kJointCount; ++j) {
      JointVector qd = q;
      qd(j) += kDelta;
      jac.col(j) = pose_error(estimation::flange_pose(qd), estimation::flange_pose(q)) / kDelta;
    }
    const Eigen::Matrix<double, 6, 6> jjt =
        jac * jac.transpose() + kDamping * kDamping * Eigen::Matrix<double, 6, 6>::Identity();
    // Minimum-norm steps keep the redundant elbow near the seed.
    const JointVector dq = jac.transpose() * jjt.inverse() * e;
    q += dq;
  }
  return std::nullopt;
}

}  // namespace palpa::daemon::explorer
