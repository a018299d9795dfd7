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

#include "estimation/pose_set.hpp"
#include "palpa/result.hpp"
#include "robot/kinematics.hpp"

namespace palpa::estimation {

struct PosePlannerOptions {
  // palpa's balanced cross (the fields below), or the source thesis's one-sided arc, for a
  // thesis-baseline run: kThesisTiltsDeg about the start's axis perpendicular to its gravity and
  // the grasp line (grasp x when the grasp line is horizontal and gravity along −y), every pose
  // required (no tilt reduced, no pose dropped); tilt, min_tilt, diagonals and tilt_step unused.
  PoseSet pose_set = PoseSet::kPalpa;
  double tilt = 40.0 * std::numbers::pi / 180.0;      // rad, about each axis of the cross
  double min_tilt = 10.0 * std::numbers::pi / 180.0;  // rad, smallest tilt worth a pose
  bool diagonals = false;          // also tilt about the two diagonals (9 poses instead of 5)
  double max_grasp_moment = 0.04;  // N·m: bound on |gravity moment about the grasp line z|
  double mass_guess = 0.3;         // kg, for the moment bound and the expected condition number
  double com_radius_guess = 0.01;  // m: how far the COM may hang below the grasp line
  double joint_margin = 5.0 * std::numbers::pi / 180.0;  // rad kept from every joint limit
  double noise_force = 0.05;   // N per sample, for the expected condition number
  double noise_moment = 1e-3;  // N·m per sample
  // The grasp origin in the flange frame: this point is held near its start position so that the
  // arm tilts the object in place instead of sweeping it through the workspace. The default is the
  // WSG 50 with its fingers (about 15 cm along the flange z); configure it for the real tool.
  Eigen::Vector3d grasp_offset = Eigen::Vector3d(0.0, 0.0, 0.15);
  double position_tolerance = 0.02;  // m the grasp point may move when holding it exactly is not
                                     // possible within the joint limits
  double tilt_step = 2.5 * std::numbers::pi / 180.0;  // rad by which a tilt out of reach is reduced
};

struct PlannedPose {
  JointVector q = JointVector::Zero();
  Eigen::Matrix3d rotation_base_grasp = Eigen::Matrix3d::Identity();
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // in the grasp frame
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();     // tilt axis in the grasp frame (zero: start)
  double tilt = 0.0;                                  // rad
  double grasp_moment_bound = 0.0;                    // N·m: worst-case |τ_z| for the COM guess
};

struct PosePlan {
  std::vector<PlannedPose> poses;          // the start pose first
  double expected_condition_number = 0.0;  // column-scaled, of the 10-unknown LS (mass_com.hpp)
  std::vector<std::string> warnings;       // tilts reduced, poses dropped
};

// From the start joint configuration q0 (grasp line horizontal) and the tool rotation R_f→g.
// Fails when q0 itself is outside the limits or gravity at q0 lies along the grasp line.
Result<PosePlan> plan_rotate_poses(const JointVector& q0,
                                   const Eigen::Matrix3d& rotation_flange_grasp,
                                   const PosePlannerOptions& options = {});

struct IkOptions {
  double joint_margin = 5.0 * std::numbers::pi / 180.0;  // rad kept from every joint limit
  // The point whose position is held (flange frame) and how far from `target_position` it may end
  // up when the rotation and the joint limits do not allow it to be held exactly.
  Eigen::Vector3d point_in_flange = Eigen::Vector3d::Zero();
  double position_tolerance = 1e-6;  // m
  int max_iterations = 400;
};

// Joint configuration near `seed` whose flange has rotation `target_rotation` exactly (to 1e-9
// rad) and whose point `options.point_in_flange` lies within `options.position_tolerance` of
// `target_position`, every joint at least `joint_margin` inside its limit. Task-priority damped
// least squares: the rotation first, the position in its null space, the pull towards `seed` in
// what is left; a joint that would cross its limit (minus the margin) is held there and the others
// make up for it. Tries `seed` and then the wrist-only solution (joints 5-7) as starting points.
// nullopt when no starting point converges.
std::optional<JointVector> solve_ik(const Eigen::Matrix3d& target_rotation,
                                    const Eigen::Vector3d& target_position, const JointVector& seed,
                                    const IkOptions& options);

// The flange origin held exactly: solve_ik with IkOptions{joint_margin}.
std::optional<JointVector> solve_ik(const Eigen::Matrix3d& target_rotation,
                                    const Eigen::Vector3d& target_position, const JointVector& seed,
                                    double joint_margin);

}  // namespace palpa::estimation
