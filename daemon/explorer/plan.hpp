// A run's plan, made before the run and off the FRI cycle (physics.md §4): the phase list checked,
// the options checked against the limits, and the arm's motions — the lift and the rotate poses
// of estimation::plan_rotate_poses, the slide's end points — planned from the latest measured
// joint positions. Pure: the same options, request and joints give the same plan, warnings and
// all (the pose planner's reduced tilts and dropped poses go into the run's result).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "daemon/explorer/motion.hpp"
#include "daemon/explorer/options.hpp"
#include "daemon/explorer/rotate_sizing.hpp"
#include "estimation/trace.hpp"
#include "palpa/result.hpp"

namespace palpa::daemon::explorer {

struct ExploreRequest {
  std::optional<std::string> label;       // object name, into the trace header
  std::vector<estimation::Phase> phases;  // empty: the configured ones
};

// A run has at most one of each phase.
constexpr std::size_t kMaxPhases = 5;

struct RunPlan {
  std::vector<estimation::Phase> phases;      // the request's, or the configured ones
  bool need_arm = false;                      // rotate or slide: the arm moves
  JointVector q_start = JointVector::Zero();  // where the arm stands (need_arm only)
  JointVector q_lift = JointVector::Zero();   // rotate: the grasp point lift_height higher
  std::vector<JointVector> poses;             // rotate: the planner's poses, the start pose first
  // rotate: the candidate pose sets, largest tilt about the grasp line first (rotate_sizing.hpp);
  // `poses` and `warnings` are the first's until the level hold picks one (its poses and warnings
  // are then swapped in: no allocation on the cycle).
  std::vector<RotateOption> rotate_options;
  std::vector<JointVector> slide_ends;  // slide: one end point per slide speed
  std::vector<std::string> warnings;    // the pose planner's (tilts reduced, poses dropped)
};

// Whether `phases` lists `phase`.
bool has_phase(const std::vector<estimation::Phase>& phases, estimation::Phase phase);

// Fails for a bad phase list (empty, more than five, duplicates, not beginning with the approach —
// contact or pad_calibration — or an approach phase later on), for options that break the limits,
// without `latest_q` when the arm must move, and when a motion cannot be planned.
Result<RunPlan> plan_run(const ExplorerOptions& options, const ExploreRequest& request,
                         const std::optional<JointVector>& latest_q);

}  // namespace palpa::daemon::explorer
