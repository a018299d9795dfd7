// plan_run: the checks and the motion planning start() does before a run (plan.hpp).
#include "daemon/explorer/plan.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

#include "estimation/frames.hpp"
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
  if (!(o.rotate_grip_max >= o.rotate_grip_force) || !(o.rotate_grip_max <= max_grip)) {
    return fail("rotate_grip_max must lie between rotate_grip_force and limits.max_grip_force");
  }
  // The plan must stay below what the slip check calls slip (safety.cpp).
  if (!(o.torsion_margin > 0.0) || !(o.torsion_margin < o.slip_fraction) ||
      !(o.com_hang_bound >= 0.0)) {
    return fail(
        "explorer options: torsion_margin must lie in 0..slip_fraction and com_hang_bound must not "
        "be negative");
  }
  if (!(o.sample_period > 0.0) || !(o.max_run_time > 0.0) || !(o.limits.joint_speed_limit > 0.0) ||
      o.slide_speeds.empty()) {
    return fail(
        "explorer options: sample_period, max_run_time, joint_speed_limit must be positive and "
        "slide_speeds non-empty");
  }
  return {};
}

// One candidate of the rotate phase: the pose planner's poses with the tilt about the grasp line
// capped at `max_tilt` (negative: no tilt about the grasp line at all).
Result<RotateOption> plan_rotate_option(const ExplorerOptions& o, const JointVector& q_lift,
                                        double max_tilt) {
  // The planner bounds each pose's gravity moment about the grasp line by
  // mass_guess · com_radius_guess · |(ĝ0 × g)_z| (pose_planner.cpp), which for a tilt θ about the
  // grasp line is that product times |g| sin θ: with the product 1 kg·m, max_grasp_moment caps θ.
  // The moment of the object itself is the level hold's business (rotate_sizing.hpp).
  estimation::PosePlannerOptions p = o.poses;
  p.mass_guess = 1.0;
  p.com_radius_guess = 1.0;
  const double g = estimation::gravity_in_grasp(Eigen::Matrix3d::Identity()).norm();
  // None about the grasp line: a bound above rounding (the tilts about the other axis have a zero
  // moment bound) and far below any tilt of at least min_tilt.
  p.max_grasp_moment = max_tilt < 0.0 ? 1e-9 : g * std::sin(max_tilt) * (1.0 + 1e-9);
  auto poses = estimation::plan_rotate_poses(q_lift, o.rotation_flange_grasp, p);
  if (!poses) {
    return fail("rotate: pose planning failed: " + poses.error().message);
  }
  if (poses->poses.size() < 2) {
    return fail("rotate: the pose planner gave fewer than two poses");
  }
  RotateOption option;
  for (const auto& pose : poses->poses) {
    option.poses.push_back(pose.q);
    option.gravity.push_back(pose.gravity);
    // The grasp line is the planner's first tilt axis when it is horizontal at the start.
    if (std::abs(pose.axis.z()) > 0.7) {
      option.grasp_line_tilt = std::max(option.grasp_line_tilt, std::abs(pose.tilt));
    }
  }
  option.warnings = std::move(poses->warnings);
  return option;
}

// Rotate: the lift, then the candidate pose sets from the lifted configuration — the planner's
// tilts, then the tilt about the grasp line reduced by grasp_line_tilt_step down to the
// planner's min_tilt, then none about it (rotate_sizing.hpp picks one after the level hold).
Status plan_rotate(const ExplorerOptions& o, RunPlan& plan) {
  auto lift = translate_flange(plan.q_start, Eigen::Vector3d(0.0, 0.0, o.lift_height),
                               o.poses.joint_margin);
  if (!lift) {
    return fail("rotate: lifting the object is out of the arm's reach");
  }
  plan.q_lift = *lift;
  double cap = o.poses.tilt;
  for (;;) {
    const bool last = cap < o.poses.min_tilt - 1e-9;
    auto option = plan_rotate_option(o, plan.q_lift, last ? -1.0 : cap);
    if (!option) {
      // Only the planner's own tilts must succeed; a smaller candidate that fails is left out.
      if (plan.rotate_options.empty()) {
        return fail(option.error().message);
      }
    } else if (plan.rotate_options.empty() ||
               option->grasp_line_tilt < plan.rotate_options.back().grasp_line_tilt - 1e-9) {
      plan.rotate_options.push_back(std::move(*option));
    }
    if (last) {
      break;
    }
    cap = std::min(cap, plan.rotate_options.back().grasp_line_tilt) - o.grasp_line_tilt_step;
  }
  plan.poses = plan.rotate_options.front().poses;
  plan.warnings = plan.rotate_options.front().warnings;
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
