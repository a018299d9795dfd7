// run_fraction and notify_progress (progress.hpp).
#include "daemon/explorer/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace palpa::daemon::explorer::detail {

double run_fraction(const RunState& s) noexcept {
  if (s.plan.phases.empty()) {
    return 0.0;
  }
  double within = 0.0;
  const auto part = [](int done, std::size_t total) {
    return total == 0
               ? 1.0
               : std::clamp(static_cast<double>(done) / static_cast<double>(total), 0.0, 1.0);
  };
  switch (s.stage) {
    case Stage::kTare:
      within = 0.1;
      break;
    case Stage::kApproach:
      within = 0.3;
      break;
    case Stage::kContactHold:
      within = 0.5;
      break;
    case Stage::kStepMove:
    case Stage::kStepSettle:
    case Stage::kStepHold:
      within = part(s.step, static_cast<std::size_t>(std::max(1, s.steps.steps_total)) + 1);
      break;
    case Stage::kSlideOpen:
      within = 0.05;
      break;
    case Stage::kGrip:
      // rotate's second grasp, at the grip its level hold asked for, comes after the lift.
      within = s.rotate.sized && s.grip.after == Stage::kLift ? 0.1 : 0.05;
      break;
    case Stage::kLift:
    case Stage::kLevelHold:
    case Stage::kRegripDown:
    case Stage::kRegripOpen:
      within = 0.1;
      break;
    case Stage::kPoseMove:
    case Stage::kPoseHold:
      within = 0.1 + 0.8 * part(s.rotate.pose_index, s.plan.poses.size());
      break;
    case Stage::kPutDown:
    case Stage::kSlideReturn:
      within = 0.95;
      break;
    case Stage::kSlideSettle:
      within = 0.1;
      break;
    case Stage::kSlideMove:
    case Stage::kSlideStop:
    case Stage::kSlideHold:
      within = 0.1 + 0.8 * part(s.slide.slide_index, s.plan.slide_ends.size());
      break;
    case Stage::kIdle:
    case Stage::kWaitCommanding:
      within = 0.0;
      break;
  }
  return std::clamp(
      (static_cast<double>(s.phase_index) + within) / static_cast<double>(s.plan.phases.size()),
      0.0, 1.0);
}

int phase_steps(const RunState& s) noexcept {
  if (!s.phase) {
    return 0;
  }
  switch (*s.phase) {
    case Phase::kContact:
      return 1;
    case Phase::kRotate:
      return static_cast<int>(s.plan.poses.size());
    case Phase::kSlide:
      return static_cast<int>(s.plan.slide_ends.size());
    case Phase::kSqueeze:
    case Phase::kPadCalibration: {
      const bool stepping = s.stage == Stage::kStepMove || s.stage == Stage::kStepSettle ||
                            s.stage == Stage::kStepHold;
      return stepping ? s.steps.steps_total + 1 : 0;
    }
  }
  return 0;
}

void notify_progress(RunState& s, RunSink& sink) noexcept {
  s.progress.step = s.step;
  s.progress.steps = phase_steps(s);
  s.progress.fraction = run_fraction(s);
  if (s.stage != s.notified_stage || s.step != s.notified_step ||
      std::abs(s.progress.fraction - s.notified_fraction) >= 0.01) {
    s.notified_stage = s.stage;
    s.notified_step = s.step;
    s.notified_fraction = s.progress.fraction;
    sink.progress(s.progress);
  }
}

}  // namespace palpa::daemon::explorer::detail
