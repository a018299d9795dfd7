// Arm motion for the explorer: joint-space interpolation within a joint speed limit (evaluated on
// the cycle, allocation-free) and the small Cartesian moves it plans before a run (lift, slide).
#pragma once

#include <Eigen/Core>

#include <optional>

#include "robot/kinematics.hpp"

namespace palpa::daemon::explorer {

using estimation::JointVector;

enum class Profile {
  kLinear,  // constant joint speed (slide: constant finger speed)
  kSmooth,  // minimum jerk, zero speed and acceleration at both ends (poses, lift)
};

// One joint-space move from `from` to `to` starting at t0. Every joint reaches its end together.
struct JointMotion {
  JointVector from = JointVector::Zero();
  JointVector to = JointVector::Zero();
  double t0 = 0.0;
  double duration = 0.0;
  Profile profile = Profile::kSmooth;

  JointVector at(double t) const noexcept;
  bool done(double t) const noexcept { return t >= t0 + duration; }
  // Peak joint speed of the move, rad/s.
  double peak_speed() const noexcept;
};

// The shortest move from `from` to `to` whose peak joint speed stays at `speed_limit` (rad/s).
JointMotion plan_joint_motion(const JointVector& from, const JointVector& to, double t0,
                              double speed_limit, Profile profile) noexcept;

// Joints near `seed` that move the flange by `translation` (base frame) with its rotation kept.
// Damped least squares on the forward kinematics of physics.md §6; nullopt when it does not
// converge to 1e-7 m / 1e-7 rad or leaves the joint limits minus `joint_margin`.
std::optional<JointVector> translate_flange(const JointVector& seed,
                                            const Eigen::Vector3d& translation,
                                            double joint_margin);

}  // namespace palpa::daemon::explorer
