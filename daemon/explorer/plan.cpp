// plan_run: the checks and the motion planning start() does before a run (plan.hpp).
#include "daemon/explorer/plan.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cstddef>
#include <utility>

#include "estimation/pose_planner.hpp"
#include "robot/kinematics.hpp"

namespace palpa::daemon::explorer {
namespace {

using estimation::Phase;

Status check_phase_list(const std::vector<Phase>& phases) {
  if (phases.empty()) {
    return fail("the phase list is empty");
  }
  if (phases.size() > kMaxPhases) {
    return fail("the phase list has more than 5 phases");
  }
  for (std::size_t i = 0; i < phases.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (phases[i] == phases[j]) {
        return fail(std::string("phase ") + estimation::to_string(phases[i]) + " is listed twice");
      }
    }
  }
  // Every phase works from the contact width and the free-air tare: the approach comes first.
  const bool approach_first =
      phases.front() == Phase::kContact || phases.front() == Phase::kPadCalibration;
  if (!approach_first) {
    return fail(
        std::string("the first phase must be contact or pad_calibration (the approach), got ") +
        estimation::to_string(phases.front()));
  }
  for (std::size_t i = 1; i < phases.size(); ++i) {
    if (phases[i] == Phase::kContact || phases[i] == Phase::kPadCalibration) {
      return fail(std::string("phase ") + estimation::to_string(phases[i]) +
                  " approaches the object and can only come first");
    }
  }
  return {};
}

Status check_options(const ExplorerOptions& o) {
  const double max_grip = o.limits.max_grip_force;
  const std::pair<const char*, double> forces[] = {{"rotate_grip_force", o.rotate_grip_force},
                                                   {"slide_grip_force", o.slide_grip_force},
                                                   {"squeeze_max_force", o.squeeze_max_force}};
  for (const auto& [name, value] : forces) {
    if (!(value <= max_grip) || !(value > o.contact_threshold)) {
      return fail(std::string(name) +
                  " must lie above the contact threshold and not above limits.max_grip_force");
    }
  }
  if (!(o.sample_period > 0.0) || !(o.max_run_time > 0.0) || !(o.limits.joint_speed_limit > 0.0) ||
      o.slide_speeds.empty()) {
    return fail(
        "explorer options: sample_period, max_run_time, joint_speed_limit must be positive and "
        "slide_speeds non-empty");
  }
  return {};
}

// Rotate: the lift, then the planner's poses from the lifted configuration.
Status plan_rotate(const ExplorerOptions& o, RunPlan& plan) {
  auto lift = translate_flange(plan.q_start, Eigen::Vector3d(0.0, 0.0, o.lift_height),
                               o.poses.joint_margin);
  if (!lift) {
    return fail("rotate: lifting the object is out of the arm's reach");
  }
  plan.q_lift = *lift;
  auto poses = estimation::plan_rotate_poses(plan.q_lift, o.rotation_flange_grasp, o.poses);
  if (!poses) {
    return fail("rotate: pose planning failed: " + poses.error().message);
  }
  if (poses->poses.size() < 2) {
    return fail("rotate: the pose planner gave fewer than two poses");
  }
  for (const auto& p : poses->poses) {
    plan.poses.push_back(p.q);
  }
  plan.warnings = std::move(poses->warnings);
  return {};
}

// Slide: along grasp −y first, then back, one leg per slide speed: the fingers end near where they
// began.
Status plan_slide(const ExplorerOptions& o, RunPlan& plan) {
  JointVector q = plan.q_start;
  const Eigen::Vector3d y_grasp =
      estimation::grasp_rotation(plan.q_start, o.rotation_flange_grasp).col(1);
  for (std::size_t i = 0; i < o.slide_speeds.size(); ++i) {
    const double speed = o.slide_speeds[i];
    if (!(speed > 0.0)) {
      return fail("slide: every slide speed must be positive");
    }
    const double direction = i % 2 == 0 ? -1.0 : 1.0;
    auto end =
        translate_flange(q, direction * speed * o.slide_time * y_grasp, o.poses.joint_margin);
    if (!end) {
      return fail("slide: the motion is out of the arm's reach");
    }
    const double joint_speed = (*end - q).cwiseAbs().maxCoeff() / o.slide_time;
    if (joint_speed > o.limits.joint_speed_limit) {
      return fail("slide: a slide speed needs joint speeds above limits.joint_speed_limit");
    }
    plan.slide_ends.push_back(*end);
    q = *end;
  }
  return {};
}

}  // namespace

bool has_phase(const std::vector<Phase>& phases, Phase phase) {
  return std::find(phases.begin(), phases.end(), phase) != phases.end();
}

Result<RunPlan> plan_run(const ExplorerOptions& options, const ExploreRequest& request,
                         const std::optional<JointVector>& latest_q) {
  RunPlan plan;
  plan.phases = request.phases.empty() ? options.phases : request.phases;
  if (auto ok = check_phase_list(plan.phases); !ok) {
    return fail(ok.error().message);
  }
  if (auto ok = check_options(options); !ok) {
    return fail(ok.error().message);
  }
  plan.need_arm = has_phase(plan.phases, Phase::kRotate) || has_phase(plan.phases, Phase::kSlide);
  if (!plan.need_arm) {
    return plan;
  }
  if (!latest_q) {
    return fail("no FRI state yet: the arm's joint positions are needed to plan the motions");
  }
  plan.q_start = *latest_q;
  if (has_phase(plan.phases, Phase::kRotate)) {
    if (auto ok = plan_rotate(options, plan); !ok) {
      return fail(ok.error().message);
    }
  }
  if (has_phase(plan.phases, Phase::kSlide)) {
    if (auto ok = plan_slide(options, plan); !ok) {
      return fail(ok.error().message);
    }
  }
  return plan;
}

}  // namespace palpa::daemon::explorer
