// pad_calibration and squeeze: closing position steps from the contact width,
// each moved to, settled and held; the step that would pass squeeze_max_force is not made.
#include <algorithm>
#include <cmath>

#include "daemon/explorer/cycle.hpp"

namespace palpa::daemon::explorer::detail {

using estimation::EventKind;

void Cycle::begin_squeeze() noexcept {
  start_sampling();
  send(GripperCommandKind::kSetForceLimit, 0.0, 0.0, closing_limit(), true);
  s_.steps.steps_total = o_.squeeze_steps;
  s_.steps.step_size = o_.squeeze_step;
  start_step(0);
}

void Cycle::start_step(int index) noexcept {
  s_.step = index;
  s_.steps.step_target = std::max(0.0, s_.contact_width - s_.steps.step_size * index);
  // A step's time follows from how far the fingers travel: after rotate's grip a soft object
  // stands compressed by grip · compliance (23 mm for the foam brick at 8 N), which the first step
  // opens back at step_speed; step_timeout is what the motion may take beyond that.
  s_.steps.step_timeout =
      o_.step_timeout + std::abs(s_.steps.step_target - in_.gripper.width) / o_.step_speed;
  send(GripperCommandKind::kMove, s_.steps.step_target, o_.step_speed, 0.0, index != 0);
  enter(Stage::kStepMove);
}

void Cycle::step_steps() noexcept {
  StepState& st = s_.steps;
  switch (s_.stage) {
    case Stage::kStepMove:
      if (s_.gripper.awaited_done) {
        enter(Stage::kStepSettle);
      } else if (in_stage() > st.step_timeout) {
        do_abort("gripper step did not complete within step_timeout");
      }
      return;

    case Stage::kStepSettle:
      if (in_stage() >= o_.step_settle) {
        event(EventKind::kSettled);
        st.hold_sum = 0.0;
        st.hold_n = 0;
        enter(Stage::kStepHold);
      }
      return;

    case Stage::kStepHold:
      st.hold_sum += mean_normal();
      ++st.hold_n;
      if (in_stage() >= o_.step_hold) {
        const double mean = st.hold_sum / std::max(1, st.hold_n);
        st.force_prev = s_.step == 0 ? mean : st.force_cur;
        st.force_cur = mean;
        // The next step is not made when its force, extrapolated from the last increase with a
        // margin for the pads' stiffening, would pass squeeze_max_force.
        const double next = st.force_cur + 1.5 * std::max(0.0, st.force_cur - st.force_prev);
        if (s_.step >= st.steps_total || next > closing_limit()) {
          end_phase();
        } else {
          start_step(s_.step + 1);
        }
      }
      return;

    default:
      return;
  }
}

}  // namespace palpa::daemon::explorer::detail
