// slide: the fingers open off the object, close with the light slide grip
// (Cycle::begin_grip), then the arm slides at each planned speed, stops and holds; at the end the
// gripper opens and the arm returns to the start.
#include <algorithm>

#include "daemon/explorer/cycle.hpp"

namespace palpa::daemon::explorer::detail {

using estimation::EventKind;

void Cycle::begin_slide() noexcept {
  send(GripperCommandKind::kMove, s_.contact_width + o_.slide_open_margin, o_.step_speed, 0.0,
       true);
  enter(Stage::kSlideOpen);
}

void Cycle::step_slide() noexcept {
  const auto& ends = s_.plan.slide_ends;
  int& slide_index = s_.slide.slide_index;
  switch (s_.stage) {
    case Stage::kSlideOpen:
      if (s_.gripper.awaited_done) {
        begin_grip(o_.slide_grip_force, Stage::kSlideSettle);
      } else if (in_stage() > o_.step_timeout) {
        do_abort("the gripper did not open before the slide within step_timeout");
      }
      return;

    case Stage::kSlideSettle:
      if (in_stage() >= o_.slide_settle) {
        slide_index = 0;
        s_.step = 0;
        move_arm(ends[0], Profile::kLinear, o_.slide_time);
        enter(Stage::kSlideMove);
      }
      return;

    case Stage::kSlideMove:
      s_.arm.target = s_.arm.motion.at(now());
      if (s_.arm.motion.done(now())) {
        enter(Stage::kSlideStop);
      }
      return;

    case Stage::kSlideStop:
      if (arm_settled()) {
        event(EventKind::kStop);
        enter(Stage::kSlideHold);
      } else if (motion_late()) {
        do_abort("the arm did not stop after a slide");
      }
      return;

    case Stage::kSlideHold:
      if (in_stage() >= o_.slide_hold) {
        ++slide_index;
        if (static_cast<std::size_t>(slide_index) >= ends.size()) {
          end_phase();
        } else {
          s_.step = slide_index;
          move_arm(ends[static_cast<std::size_t>(slide_index)], Profile::kLinear, o_.slide_time);
          enter(Stage::kSlideMove);
        }
      }
      return;

    case Stage::kSlideReturn:
      s_.arm.target = s_.arm.motion.at(now());
      if (arm_settled()) {
        next_phase();
      } else if (motion_late()) {
        do_abort("the arm did not return after the slide");
      }
      return;

    default:
      return;
  }
}

void Cycle::end_slide() noexcept {
  send(GripperCommandKind::kRelease, std::max(s_.start_width, s_.contact_width), o_.open_speed, 0.0,
       true);
  move_arm(s_.plan.q_start, Profile::kSmooth);
  enter(Stage::kSlideReturn);
}

}  // namespace palpa::daemon::explorer::detail
