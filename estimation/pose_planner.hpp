// Rotate-phase pose planning (physics.md §3.1): a set of grasp orientations that balances gravity
// about the two axes perpendicular to the start pose's gravity, turned into iiwa joint targets
// within the joint limits, each pose keeping the gravity moment about the grasp line under a bound
// so that the object does not pivot in the grasp.
#pragma once

#include <Eigen/Core>

#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "estimation/kinematics.hpp"
#include "palpa/result.hpp"

namespace palpa::estimation {

struct PosePlannerOptions {
  double tilt = 40.0 * std::numbers::pi / 180.0;  // rad, about each axis of the cross
  double min_tilt = 10.0 * std::numbers::pi / 180.0;  // rad, smallest tilt worth a pose
  bool diagonals = false;           // also tilt about the two diagonals (9 poses instead of 5)
  double max_grasp_moment = 0.04;   // N·m: bound on |gravity moment about the grasp line z|
  double mass_guess = 0.3;          // kg, for the moment bound and the expected condition number
  double com_radius_guess = 0.01;   // m: how far the COM may hang below the grasp line
  double joint_margin = 5.0 * std::numbers::pi / 180.0;  // rad kept from every joint limit
  double noise_force = 0.05;        // N per sample, for the expected condition number
  double noise_moment = 1e-3;       // N·m per sample
};

struct PlannedPose {
  JointVector q = JointVector::Zero();
  Eigen::Matrix3d rotation_base_grasp = Eigen::Matrix3d::Identity();
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // in the grasp frame
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();     // tilt axis in the grasp frame (zero: start)
  double tilt = 0.0;                                  // rad
  double grasp_moment_bound = 0.0;  // N·m: worst-case |τ_z| for the COM guess
};

struct PosePlan {
  std::vector<PlannedPose> poses;          // the start pose first
  double expected_condition_number = 0.0;  // column-scaled, of the 10-unknown LS (mass_com.hpp)
  std::vector<std::string> warnings;       // tilts reduced, poses dropped
};

// From the start joint configuration q0 (grasp line horizontal) and the tool rotation R_f→g.
// Fails when q0 itself is outside the limits or gravity at q0 lies along the grasp line.
Result<PosePlan> plan_rotate_poses(const JointVector& q0, const Eigen::Matrix3d& rotation_flange_grasp,
                                   const PosePlannerOptions& options = {});

// Joint configuration near `seed` whose flange has rotation `target` (and position
// `target_position`), by damped least squares; nullopt when it does not converge within the limits.
std::optional<JointVector> solve_ik(const Eigen::Matrix3d& target_rotation,
                                    const Eigen::Vector3d& target_position, const JointVector& seed,
                                    double joint_margin);

}  // namespace palpa::estimation
