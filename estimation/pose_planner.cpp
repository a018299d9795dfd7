#include "estimation/pose_planner.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "estimation/frames.hpp"
#include "estimation/mass_com.hpp"

namespace palpa::estimation {
std::optional<JointVector> solve_ik(const Eigen::Matrix3d& target_rotation,
                                    const Eigen::Vector3d& target_position, const JointVector& seed,
                                    double joint_margin) {
  JointVector q = seed;
  const JointVector limits = joint_limits();
  const double lambda = 1e-2;
  for (int it = 0; it < 300; ++it) {
    const Pose pose = flange_pose(q);
    Eigen::Matrix<double, 6, 1> err;
    err.head<3>() = target_position - pose.position;
    const Eigen::AngleAxisd aa(target_rotation * pose.rotation.transpose());
    err.tail<3>() = aa.angle() * aa.axis();
    if (err.head<3>().norm() < 1e-6 && err.tail<3>().norm() < 1e-6) {
      if (within_joint_limits(q, joint_margin)) return q;
      return std::nullopt;
    }
    // Numerical Jacobian of [position; rotation vector] (robust, cheap for 7 joints).
    Eigen::Matrix<double, 6, kJointCount> j;
    for (int k = 0; k < kJointCount; ++k) {
      JointVector qp = q;
      qp(k) += 1e-7;
      const Pose pp = flange_pose(qp);
      j.block<3, 1>(0, k) = (pp.position - pose.position) / 1e-7;
      const Eigen::AngleAxisd d(pp.rotation * pose.rotation.transpose());
      j.block<3, 1>(3, k) = d.angle() * d.axis() / 1e-7;
    }
    const Eigen::Matrix<double, 6, 6> jjt =
        j * j.transpose() + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity();
    JointVector dq = j.transpose() * jjt.inverse() * err;
    // Null-space pull towards the seed keeps the elbow where it started.
    const Eigen::Matrix<double, kJointCount, 6> pinv_j = j.transpose() * jjt.inverse();
    const Eigen::Matrix<double, kJointCount, kJointCount> null =
        Eigen::Matrix<double, kJointCount, kJointCount>::Identity() - pinv_j * j;
    dq += null * (seed - q) * 0.1;
    const double max_step = dq.cwiseAbs().maxCoeff();
    if (max_step > 0.2) dq *= 0.2 / max_step;
    q += dq;
    for (int k = 0; k < kJointCount; ++k) {
      q(k) = std::clamp(q(k), -limits(k), limits(k));
    }
  }
  return std::nullopt;
}

Result<PosePlan> plan_rotate_poses(const JointVector& q0, const Eigen::Matrix3d& r_f_g,
                                   const PosePlannerOptions& options) {
  if (!within_joint_limits(q0, options.joint_margin)) {
    return fail("pose planner: the start configuration is outside the joint limits");
  }
  const Pose start = flange_pose(q0);
  const Eigen::Matrix3d r0 = start.rotation * r_f_g;
  const Eigen::Vector3d g0 = gravity_in_grasp(r0);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();  // the grasp line
  if (g0.normalized().cross(z).norm() < 0.5) {
    return fail("pose planner: gravity at the start pose lies (nearly) along the grasp line");
  }
  // The two axes perpendicular to the start gravity: the grasp line z and the one completing it.
  const Eigen::Vector3d a = (z - z.dot(g0.normalized()) * g0.normalized()).normalized();
  const Eigen::Vector3d b = g0.normalized().cross(a).normalized();
  std::vector<Eigen::Vector3d> axes{a, b};
  if (options.diagonals) {
    axes.push_back((a + b).normalized());
    axes.push_back((a - b).normalized());
  }
  PosePlan plan;
  PlannedPose first;
  first.q = q0;
  first.rotation_base_grasp = r0;
  first.gravity = g0;
  // Once grasped, an object pivots until its COM hangs below the grasp line: take the COM at
  // com_radius_guess along the start gravity. A pose's gravity moment about the grasp line is then
  // m·R·|(ĝ0 × g)_z| (zero at the start pose, m·R·|g|·sin θ for a tilt θ about the grasp line).
  const Eigen::Vector3d hanging = options.com_radius_guess * g0.normalized();
  auto moment_bound = [&](const Eigen::Vector3d& g) {
    return options.mass_guess * std::abs(hanging.cross(g).z());
  };
  first.grasp_moment_bound = moment_bound(g0);
  plan.poses.push_back(first);
  for (const Eigen::Vector3d& axis : axes) {
    for (double sign : {1.0, -1.0}) {
      bool placed = false;
      for (double tilt = options.tilt; tilt >= options.min_tilt - 1e-12; tilt -= 5.0 * std::numbers::pi / 180.0) {
        // Rotating the body about its own axis: R_b→g' = R_b→g · Rot(axis, θ).
        const Eigen::Matrix3d r = r0 * Eigen::AngleAxisd(sign * tilt, axis).toRotationMatrix();
        const Eigen::Vector3d g = gravity_in_grasp(r);
        const double bound = moment_bound(g);
        if (bound > options.max_grasp_moment) continue;
        const auto q = solve_ik(r * r_f_g.transpose(), start.position, q0, options.joint_margin);
        if (!q) continue;
        PlannedPose p;
        p.q = *q;
        p.rotation_base_grasp = r;
        p.gravity = g;
        p.axis = axis;
        p.tilt = sign * tilt;
        p.grasp_moment_bound = bound;
        if (std::abs(tilt - options.tilt) > 1e-9) {
          plan.warnings.push_back("tilt about [" + std::to_string(axis.x()) + ", " +
                                  std::to_string(axis.y()) + ", " + std::to_string(axis.z()) +
                                  "] reduced to " + std::to_string(tilt * 180.0 / std::numbers::pi) + " deg");
        }
        plan.poses.push_back(p);
        placed = true;
        break;
      }
      if (!placed) {
        plan.warnings.push_back("no reachable pose within the moment bound for one tilt direction");
      }
    }
  }
  // Expected conditioning of the 10-unknown LS of mass_com.hpp for this set.
  Eigen::MatrixXd design(static_cast<Eigen::Index>(6 * plan.poses.size()), 10);
  for (std::size_t i = 0; i < plan.poses.size(); ++i) {
    Eigen::Matrix<double, 6, 10> rows = mass_com_design(plan.poses[i].gravity);
    rows.topRows<3>() /= options.noise_force;
    rows.bottomRows<3>() /= options.noise_moment;
    design.middleRows(static_cast<Eigen::Index>(6 * i), 6) = rows;
  }
  plan.expected_condition_number = column_scaled_condition(design);
  return plan;
}

}  // namespace palpa::estimation
