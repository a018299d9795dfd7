#include "estimation/pose_planner.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>

#include "estimation/frames.hpp"
#include "estimation/mass_com.hpp"

namespace palpa::estimation {
namespace {

constexpr double kRotationTolerance = 1e-9;  // rad

// Rotation vector of R (axis · angle), in the frame R's columns are expressed in.
Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

using Jacobian3 = Eigen::Matrix<double, 3, kJointCount>;
using JointMatrix = Eigen::Matrix<double, kJointCount, kJointCount>;

// Truncated pseudo-inverse of a 3×7 Jacobian through the eigen-decomposition of J·Jᵀ: directions
// with a singular value below `cutoff` (a singular arm) are left alone instead of being amplified.
// Truncated rather than damped so that I − J⁺J is an exact projector: the lower-priority tasks
// then never disturb the higher ones.
Eigen::Matrix<double, kJointCount, 3> truncated_pinv(const Jacobian3& j, double cutoff) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(j * j.transpose());
  Eigen::Vector3d inv;
  for (int i = 0; i < 3; ++i) {
    const double lambda = eig.eigenvalues()(i);
    inv(i) = lambda > cutoff * cutoff ? 1.0 / lambda : 0.0;
  }
  return j.transpose() * eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
}

struct IkTask {
  Eigen::Matrix3d rotation;  // flange, base frame
  Eigen::Vector3d position;  // of the held point, base frame
  bool hold_position = true;
  JointVector seed;  // the null-space pull goes towards it
  std::array<bool, kJointCount> movable{true, true, true, true, true, true, true};
};

struct IkOutcome {
  JointVector q;
  double rotation_error = 0.0;
  double position_error = 0.0;
};

// One task-priority iteration sequence from `start`; the joints stay within their limits minus
// the margin throughout.
IkOutcome run_ik(const IkTask& task, JointVector q, const IkOptions& options) {
  const JointVector bound = joint_limits().array() - options.joint_margin;
  constexpr double kCutoff = 1e-4;
  constexpr double kSeedGain = 0.1;
  constexpr double kMaxStep = 0.2;  // rad per iteration and joint
  IkOutcome out;
  // Against the limits the iteration can cycle between held and free joints without getting
  // closer: stop when the errors have not improved for a while.
  constexpr int kPatience = 25;
  double best = std::numeric_limits<double>::infinity();
  int since_best = 0;
  for (int it = 0; it < options.max_iterations; ++it) {
    const Pose pose = flange_pose(q);
    const Eigen::Vector3d e_r = rotation_vector(task.rotation * pose.rotation.transpose());
    const Eigen::Vector3d e_p =
        task.position - (pose.position + pose.rotation * options.point_in_flange);
    out = {q, e_r.norm(), e_p.norm()};
    const double progress = out.rotation_error + out.position_error;
    if (progress < best * (1.0 - 1e-6)) {
      best = progress;
      since_best = 0;
    } else if (++since_best > kPatience) {
      break;
    }
    const Eigen::Matrix<double, 6, kJointCount> jac = flange_jacobian(q, options.point_in_flange);
    // Joints at their bound whose step would push further out are held; the loop re-solves
    // without them until no step crosses a bound.
    std::array<bool, kJointCount> active = task.movable;
    JointVector dq = JointVector::Zero();
    JointVector fixed = JointVector::Zero();  // held joints go to their bound and stay there
    for (int pass = 0; pass <= kJointCount; ++pass) {
      JointMatrix w = JointMatrix::Zero();
      for (int k = 0; k < kJointCount; ++k) {
        if (active[static_cast<std::size_t>(k)]) {
          w(k, k) = 1.0;
        }
      }
      const Eigen::Vector3d e_r_left = e_r - jac.bottomRows<3>() * fixed;
      const Eigen::Vector3d e_p_left = e_p - jac.topRows<3>() * fixed;
      const Jacobian3 jr = jac.bottomRows<3>() * w;
      const Jacobian3 jp = jac.topRows<3>() * w;
      const Eigen::Matrix<double, kJointCount, 3> jr_pinv = truncated_pinv(jr, kCutoff);
      JointVector step = jr_pinv * e_r_left;
      JointMatrix null = w - jr_pinv * jr;
      if (task.hold_position) {
        const Jacobian3 jp_null = jp * null;
        const Eigen::Matrix<double, kJointCount, 3> jp_null_pinv = truncated_pinv(jp_null, kCutoff);
        step += null * jp_null_pinv * (e_p_left - jp * step);
        null = null - null * jp_null_pinv * jp_null;
      }
      step += null * (kSeedGain * (task.seed - q));
      step = w * step;
      const double largest = step.cwiseAbs().maxCoeff();
      if (largest > kMaxStep) {
        step *= kMaxStep / largest;
      }
      bool crossed = false;
      for (int k = 0; k < kJointCount; ++k) {
        const double next = q(k) + step(k);
        if (active[static_cast<std::size_t>(k)] && std::abs(next) > bound(k)) {
          active[static_cast<std::size_t>(k)] = false;
          fixed(k) = std::copysign(bound(k), next) - q(k);
          crossed = true;
        }
      }
      dq = step + fixed;
      if (!crossed) {
        break;
      }
    }
    for (int k = 0; k < kJointCount; ++k) {
      q(k) = std::clamp(q(k) + dq(k), -bound(k), bound(k));
    }
    // Converged, or stuck against the limits: further iterations would not change the answer.
    if (dq.cwiseAbs().maxCoeff() < 1e-10) {
      break;
    }
  }
  const Pose pose = flange_pose(q);
  out.q = q;
  out.rotation_error = rotation_vector(task.rotation * pose.rotation.transpose()).norm();
  out.position_error =
      (task.position - (pose.position + pose.rotation * options.point_in_flange)).norm();
  return out;
}

}  // namespace

std::optional<JointVector> solve_ik(const Eigen::Matrix3d& target_rotation,
                                    const Eigen::Vector3d& target_position, const JointVector& seed,
                                    const IkOptions& options) {
  if (!seed.allFinite()) {
    return std::nullopt;
  }
  const JointVector bound = joint_limits().array() - options.joint_margin;
  const JointVector start = seed.cwiseMax(-bound).cwiseMin(bound);
  IkTask task;
  task.rotation = target_rotation;
  task.position = target_position;
  task.seed = start;
  auto accept = [&](const IkOutcome& o) -> std::optional<JointVector> {
    if (o.rotation_error < 10.0 * kRotationTolerance &&
        o.position_error <= options.position_tolerance + 1e-9 &&
        within_joint_limits(o.q, options.joint_margin - 1e-12)) {
      return o.q;
    }
    return std::nullopt;
  };
  if (auto q = accept(run_ik(task, start, options))) {
    return q;
  }
  // A tilt in place is mostly a wrist move: solve the rotation with joints 5-7 alone, then let
  // all joints bring the held point back from there.
  IkTask wrist = task;
  wrist.hold_position = false;
  wrist.movable = {false, false, false, false, true, true, true};
  const IkOutcome w = run_ik(wrist, start, options);
  if (w.rotation_error < 10.0 * kRotationTolerance) {
    if (auto q = accept(run_ik(task, w.q, options))) {
      return q;
    }
  }
  return std::nullopt;
}

std::optional<JointVector> solve_ik(const Eigen::Matrix3d& target_rotation,
                                    const Eigen::Vector3d& target_position, const JointVector& seed,
                                    double joint_margin) {
  IkOptions options;
  options.joint_margin = joint_margin;
  return solve_ik(target_rotation, target_position, seed, options);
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
  // The grasp point stays where it was at the start (within the tolerance): the arm tilts the
  // object in place.
  IkOptions ik;
  ik.joint_margin = options.joint_margin;
  ik.point_in_flange = options.grasp_offset;
  ik.position_tolerance = options.position_tolerance;
  const Eigen::Vector3d grasp_point = start.position + start.rotation * options.grasp_offset;
  // ostringstream rather than string concatenation: GCC 12 reports a false -Wrestrict on the
  // latter at -O3.
  auto reduced = [&](const Eigen::Vector3d& axis, double tilt, const std::string& why) {
    std::ostringstream out;
    out << "tilt about [" << axis.x() << ", " << axis.y() << ", " << axis.z() << "] ";
    if (tilt > 0.0) {
      out << "reduced from ±" << options.tilt * 180.0 / std::numbers::pi << " to ±"
          << tilt * 180.0 / std::numbers::pi << " deg by " << why;
    } else {
      out << "left out: no tilt of at least ±" << options.min_tilt * 180.0 / std::numbers::pi
          << " deg is possible within " << why;
    }
    return out.str();
  };
  if (options.pose_set == PoseSet::kThesis) {
    // The thesis's arc about b, turned to point along +grasp x where it can (the recorder's and
    // the shared traces' sense); its gravity moment about the grasp line is zero (ĝ0 × g ∥ b).
    const Eigen::Vector3d axis = b.x() < 0.0 ? Eigen::Vector3d(-b) : b;
    for (std::size_t i = 1; i < kThesisTiltsDeg.size(); ++i) {
      const double tilt = kThesisTiltsDeg[i] * std::numbers::pi / 180.0;
      PlannedPose pose;
      pose.rotation_base_grasp = r0 * Eigen::AngleAxisd(tilt, axis).toRotationMatrix();
      pose.gravity = gravity_in_grasp(pose.rotation_base_grasp);
      pose.axis = axis;
      pose.tilt = tilt;
      pose.grasp_moment_bound = moment_bound(pose.gravity);
      const auto q = solve_ik(pose.rotation_base_grasp * r_f_g.transpose(), grasp_point, q0, ik);
      if (!q) {
        std::ostringstream out;
        out << "pose planner: the thesis pose at " << kThesisTiltsDeg[i]
            << " deg is outside the joint limits";
        return fail(out.str());
      }
      pose.q = *q;
      plan.poses.push_back(pose);
    }
    axes.clear();  // no cross
  }
  for (const Eigen::Vector3d& axis : axes) {
    // Both signs get the same tilt, the largest both can reach within the joint limits and the
    // moment bound, so that the set stays balanced about this axis.
    bool placed = false;
    std::string limited_by;
    // the tilts tried are the repeated differences, bit for bit the plans that the recorded
    // captures (tests/data) hold.
    // NOLINTNEXTLINE(clang-analyzer-security.FloatLoopCounter)
    for (double tilt = options.tilt; tilt >= options.min_tilt - 1e-12; tilt -= options.tilt_step) {
      std::array<PlannedPose, 2> pair;
      bool ok = true;
      for (std::size_t k = 0; k < 2 && ok; ++k) {
        const double sign = k == 0 ? 1.0 : -1.0;
        // Rotating the body about its own axis: R_b→g' = R_b→g · Rot(axis, θ).
        const Eigen::Matrix3d r = r0 * Eigen::AngleAxisd(sign * tilt, axis).toRotationMatrix();
        const Eigen::Vector3d g = gravity_in_grasp(r);
        const double bound = moment_bound(g);
        if (bound > options.max_grasp_moment) {
          ok = false;
          if (limited_by.empty()) {
            limited_by = "the gravity moment bound";
          }
          break;
        }
        const Eigen::Matrix3d r_flange = r * r_f_g.transpose();
        const auto q = solve_ik(r_flange, grasp_point, q0, ik);
        if (!q) {
          ok = false;
          if (limited_by.empty()) {
            limited_by = "the joint limits";
          }
          break;
        }
        pair[k].q = *q;
        pair[k].rotation_base_grasp = r;
        pair[k].gravity = g;
        pair[k].axis = axis;
        pair[k].tilt = sign * tilt;
        pair[k].grasp_moment_bound = bound;
      }
      if (!ok) {
        continue;
      }
      if (std::abs(tilt - options.tilt) > 1e-9) {
        plan.warnings.push_back(reduced(axis, tilt, limited_by));
      }
      plan.poses.push_back(pair[0]);
      plan.poses.push_back(pair[1]);
      placed = true;
      break;
    }
    if (!placed) {
      plan.warnings.push_back(reduced(axis, 0.0, limited_by));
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
