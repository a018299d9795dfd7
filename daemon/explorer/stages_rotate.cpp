// rotate (physics.md §3.1): grasped (Cycle::begin_grip), the object is lifted and held level, which
// sizes the tilts and the grip to it (rotate_sizing.hpp; a larger grip than the level hold's is
// taken by putting the object down and grasping it again, so that the grip stays constant over the
// sampled poses, physics.md §2 crosstalk); then it is carried through the chosen poses — each
// reached, settled and held — and put back down where it was.
#include <algorithm>
#include <utility>

#include "daemon/explorer/cycle.hpp"
#include "estimation/frames.hpp"

namespace palpa::daemon::explorer::detail {

using estimation::EventKind;

namespace {
// A grip within this of the level hold's is kept: a new grasp would not change the slip margin.
constexpr double kRegripStep = 0.5;  // N
}  // namespace

void Cycle::begin_rotate() noexcept {
  s_.rotate.sized = false;
  s_.rotate.level_sum.setZero();
  s_.rotate.level_n = 0;
  s_.rotate.sizing = RotateSizing{};
  begin_grip(o_.rotate_grip_force, Stage::kLift);
}

void Cycle::begin_poses() noexcept {
  start_sampling();
  s_.rotate.pose_index = 0;
  s_.step = 0;
  move_arm(s_.plan.poses[0], Profile::kSmooth);
  enter(Stage::kPoseMove);
}

void Cycle::finish_level_hold() noexcept {
  RotateState& r = s_.rotate;
  const estimation::Wrench mean = r.level_sum / static_cast<double>(std::max(1, r.level_n));
  const Eigen::Vector3d g0 = estimation::gravity_in_grasp(in_.rotation_base_grasp);
  r.sizing = size_rotate(mean, g0, s_.plan.rotate_options, o_);
  r.sized = true;
  if (!r.sizing.ok) {
    do_abort(
        "rotate: the object's moment about the grasp line needs more grip than "
        "explorer.rotate_grip_max even without tilts about it (explorer.torsion_margin)");
    return;
  }
  // The chosen candidate's poses and warnings into the plan: swaps, no allocation.
  if (r.sizing.option != 0) {
    RotateOption& chosen = s_.plan.rotate_options[r.sizing.option];
    std::swap(s_.plan.poses, chosen.poses);
    std::swap(s_.plan.warnings, chosen.warnings);
  }
  if (r.sizing.grip > o_.rotate_grip_force + kRegripStep) {
    move_arm(s_.plan.q_start, Profile::kSmooth, o_.lift_height / o_.lift_speed);
    enter(Stage::kRegripDown);
  } else {
    begin_poses();
  }
}

void Cycle::step_rotate() noexcept {
  const auto& poses = s_.plan.poses;
  int& pose_index = s_.rotate.pose_index;
  RotateState& r = s_.rotate;
  switch (s_.stage) {
    case Stage::kLift:
      s_.arm.target = s_.arm.motion.at(now());
      if (arm_settled()) {
        if (r.sized) {
          begin_poses();
        } else {
          enter(Stage::kLevelHold);
        }
      } else if (motion_late()) {
        do_abort("the arm did not reach the lift pose");
      }
      return;

    case Stage::kLevelHold: {
      // The tared pair wrench in the grasp frame (physics.md §1), d_f from the gripper width.
      const double d_f = in_.gripper.width + o_.d_offset;
      r.level_sum += estimation::grasp_wrench(in_.fingers[0].wrench - s_.tare[0],
                                              in_.fingers[1].wrench - s_.tare[1], d_f);
      ++r.level_n;
      if (in_stage() >= o_.level_hold) {
        finish_level_hold();
      }
      return;
    }

    case Stage::kRegripDown:
      s_.arm.target = s_.arm.motion.at(now());
      if (arm_settled()) {
        send(GripperCommandKind::kRelease, s_.contact_width + o_.slide_open_margin, o_.step_speed,
             0.0, true);
        enter(Stage::kRegripOpen);
      } else if (motion_late()) {
        do_abort("the arm did not put the object down for a firmer grip");
      }
      return;

    case Stage::kRegripOpen:
      if (s_.gripper.awaited_done) {
        begin_grip(r.sizing.grip, Stage::kLift);
      } else if (in_stage() > o_.grip_timeout) {
        do_abort("gripper did not open within grip_timeout for a firmer grip");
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
