// contact and pad_calibration's approach (physics.md §4): the fingers' free-air tare, the slow
// closing until the tared normal force passes the contact threshold, the hold at contact; then the
// pad_calibration steps (stages_steps.cpp) or the phase's end.
#include "daemon/explorer/cycle.hpp"

namespace palpa::daemon::explorer::detail {

using estimation::EventKind;

void Cycle::begin_approach() noexcept {
  start_sampling();
  s_.approach.tare_sum = {estimation::Wrench::Zero(), estimation::Wrench::Zero()};
  s_.approach.tare_n = 0;
  s_.approach.grip_sum = 0.0;
  enter(Stage::kTare);
}

void Cycle::step_approach() noexcept {
  ApproachState& a = s_.approach;
  switch (s_.stage) {
    case Stage::kTare:
      a.tare_sum[0] += in_.fingers[0].wrench;
      a.tare_sum[1] += in_.fingers[1].wrench;
      a.grip_sum += in_.gripper.force;
      ++a.tare_n;
      if (in_stage() >= o_.tare_time && a.tare_n > 0) {
        // The gripper's own reading is noisy (tens of mN): its mean tells whether the fingers
        // already touch something, which would make the tare wrong.
        if (a.grip_sum / a.tare_n > o_.contact_threshold) {
          do_abort(
              "the fingers are not free at the start (grip force above the contact threshold)");
          return;
        }
        s_.tare[0] = a.tare_sum[0] / a.tare_n;
        s_.tare[1] = a.tare_sum[1] / a.tare_n;
        a.contact_run = 0;
        send(GripperCommandKind::kSetForceLimit, 0.0, 0.0, closing_limit(), true);
        send(GripperCommandKind::kMove, 0.0, o_.approach_speed, 0.0, false);
        enter(Stage::kApproach);
      }
      return;

    case Stage::kApproach:
      a.contact_run = mean_normal() > o_.contact_threshold ? a.contact_run + 1 : 0;
      if (a.contact_run >= o_.contact_samples) {
        send(GripperCommandKind::kStop, 0.0, 0.0, 0.0, true);
        s_.contact_width = in_.gripper.width;
        event(EventKind::kContact, s_.contact_width);
        enter(Stage::kContactHold);
      } else if (s_.gripper.awaited_done) {
        do_abort("the gripper closed without touching an object");
      } else if (in_stage() > o_.approach_timeout) {
        do_abort("no contact within approach_timeout");
      }
      return;

    case Stage::kContactHold:
      if (in_stage() >= o_.contact_hold) {
        if (*s_.phase == Phase::kPadCalibration) {
          StepState& st = s_.steps;
          st.steps_total = o_.pad_steps;
          st.step_size = o_.pad_step;
          st.force_cur = mean_normal();
          st.force_prev = st.force_cur;
          if (st.steps_total > 0) {
            start_step(1);
          } else {
            end_phase();
          }
        } else {
          end_phase();
        }
      }
      return;

    default:
      return;
  }
}

}  // namespace palpa::daemon::explorer::detail
