// Rotate sized to the object in hand (physics.md §3.1 "Pivoting", issue 17 item 4): from the wrench
// of a level hold before the tilts, the object's mass and the part of its lever a level pose shows,
// then the largest planned tilt set and the rotate grip force (between explorer.rotate_grip_force
// and explorer.rotate_grip_max) for which the gravity moment about the grasp line stays under
// explorer.torsion_margin of the pads' torsional friction, 2 · torsion_coefficient · grip.
// Allocation-free: the explorer calls it on the FRI cycle.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

#include "daemon/explorer/motion.hpp"
#include "daemon/explorer/options.hpp"
#include "estimation/trace.hpp"

namespace palpa::daemon::explorer {

// One candidate pose set of the rotate phase: the pose planner's poses for one largest tilt about
// the grasp line, with gravity in the grasp frame at each (plan.cpp makes them, largest first).
struct RotateOption {
  std::vector<JointVector> poses;        // the start pose first
  std::vector<Eigen::Vector3d> gravity;  // per pose, grasp frame
  std::vector<std::string> warnings;     // the pose planner's, and the reduction's
  double grasp_line_tilt = 0.0;          // rad, the largest tilt about the grasp line
};

struct RotateSizing {
  bool ok = false;
  double mass = 0.0;                                // kg, |F| / |g| of the level hold
  Eigen::Vector3d lever = Eigen::Vector3d::Zero();  // m, COM across the level gravity
  std::size_t option = 0;                           // index into the candidate list
  double moment = 0.0;  // N·m, worst-case gravity moment about the grasp line of that option
  double grip = 0.0;    // N, the rotate grip force
};

// The gravity moment about the grasp line (τ_z, physics.md §1) at gravity `g` (grasp frame) of
// mass `m` whose first moment m·r across the level gravity `g0` is `first_moment`, with the COM
// anywhere up to `hang_bound` along g0, which a level pose cannot see:
// |((m·r) × g)_z| + m·hang_bound·|(ĝ0 × g)_z|.
double worst_grasp_moment(double m, const Eigen::Vector3d& first_moment, const Eigen::Vector3d& g0,
                          double hang_bound, const Eigen::Vector3d& g) noexcept;

// From the mean tared pair wrench of the level hold (grasp frame, estimation::grasp_wrench) at
// gravity g0: the mass as |F| / |g| (an upper estimate) and the lever by the mass/COM model of
// estimation::mass_com_design (its mass and moment columns, no bias: one pose cannot separate
// it), then the first of `options` whose worst
// pose moment the grip can hold under torsion_margin, the grip the least that does so (at least
// rotate_grip_force). Not ok when even the last option needs more than rotate_grip_max.
RotateSizing size_rotate(const estimation::Wrench& level_wrench, const Eigen::Vector3d& g0,
                         const std::vector<RotateOption>& options,
                         const ExplorerOptions& o) noexcept;

}  // namespace palpa::daemon::explorer
