// rotate (physics.md §3.1): grasped (Cycle::begin_grip), the object is lifted, carried through
// the planned poses — each reached, settled and held — and put back down where it was.
#include "daemon/explorer/cycle.hpp"

namespace palpa::daemon::explorer::detail {

using estimation::EventKind;

void Cycle::begin_rotate() noexcept {
  begin_grip(o_.rotate_grip_force, Stage::kLift);
}

void Cycle::step_rotate() noexcept {
  const auto& poses = s_.plan.poses;
  int& pose_index = s_.rotate.pose_index;
  switch (s_.stage) {
    case Stage::kLift:
      s_.arm.target = s_.arm.motion.at(now());
      if (arm_settled()) {
        start_sampling();
        pose_index = 0;
        s_.step = 0;
        move_arm(poses[0], Profile::kSmooth);
        enter(Stage::kPoseMove);
      } else if (motion_late()) {
        do_abort("the arm did not reach the lift pose");
      }
      return;

    case Stage::kPoseMove:
      s_.arm.target = s_.arm.motion.at(now());
      if (arm_settled()) {
        event(EventKind::kSettled);
        enter(Stage::kPoseHold);
      } else if (motion_late()) {
        do_abort("the arm did not reach a rotate pose");
      }
      return;

    case Stage::kPoseHold:
      if (in_stage() >= o_.pose_hold) {
        ++pose_index;
        if (static_cast<std::size_t>(pose_index) >= poses.size()) {
          end_phase();
        } else {
          s_.step = pose_index;
          move_arm(poses[static_cast<std::size_t>(pose_index)], Profile::kSmooth);
          enter(Stage::kPoseMove);
        }
      }
      return;

    case Stage::kPutDown:
      s_.arm.target = s_.arm.motion.at(now());
      if (arm_settled()) {
        next_phase();
      } else if (motion_late()) {
        do_abort("the arm did not put the object down");
      }
      return;

    default:
      return;
  }
}

void Cycle::end_rotate() noexcept {
  move_arm(s_.plan.q_start, Profile::kSmooth);
  enter(Stage::kPutDown);
}

}  // namespace palpa::daemon::explorer::detail
