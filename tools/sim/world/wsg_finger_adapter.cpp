#include "tools/sim/world/wsg_finger_adapter.hpp"

#include <algorithm>

namespace palpa::sim {

WorldFingerModel::WorldFingerModel(WorldDriver& driver, double no_part_margin)
    : driver_(driver), no_part_margin_(no_part_margin) {}

void WorldFingerModel::start(const MotionGoal& goal) {
  driver_.sync();
  Gripper& g = driver_.world().gripper();
  g.set_acceleration(goal.acceleration);
  g.set_force_limit(goal.force_limit);
  switch (goal.kind) {
    case MotionKind::kHoming:
      g.move(stroke(), goal.speed > 0.0 ? goal.speed : 0.05);  // homing ends open
      break;
    case MotionKind::kPosition:
      g.move(goal.width, goal.speed);
      break;
    case MotionKind::kGrasp:
      g.grasp(goal.speed, std::max(0.0, goal.width - no_part_margin_));
      break;
    case MotionKind::kRelease:
      g.release(goal.width, goal.speed);
      break;
    case MotionKind::kVelocity:
      g.velocity(goal.speed);
      break;
  }
  started_ = true;
  halted_ = false;
}

void WorldFingerModel::halt() {
  driver_.sync();
  Gripper& g = driver_.world().gripper();
  // A grip in progress keeps its force (the emulator's contract): only a motion stops.
  if (g.mode() != GripperMode::kHolding) {
    g.stop();
    halted_ = true;
  }
}

void WorldFingerModel::advance(double /*dt*/) {
  driver_.sync();
}

FingerReading WorldFingerModel::reading() const {
  const World& w = driver_.world();
  return {w.width_reading(), w.gripper().speed(), std::max(0.0, w.grip_reading())};
}

MotionOutcome WorldFingerModel::outcome() const {
  if (!started_ || halted_) {
    return MotionOutcome::kIdle;
  }
  const Gripper& g = driver_.world().gripper();
  switch (g.mode()) {
    case GripperMode::kMoving:
    case GripperMode::kGrasping:
      return MotionOutcome::kRunning;
    case GripperMode::kHolding:
      // Gripped once the force loop has reached the limit (the WSG reports the grasp then).
      return g.force() >= 0.95 * g.force_limit() ? MotionOutcome::kGripped
                                                 : MotionOutcome::kRunning;
    case GripperMode::kBlocked:
      return MotionOutcome::kBlocked;
    case GripperMode::kNoPartFound:
    case GripperMode::kPartLost:
      return MotionOutcome::kNoPart;
    case GripperMode::kIdle:
      return MotionOutcome::kReached;
  }
  return MotionOutcome::kIdle;
}

double WorldFingerModel::stroke() const {
  return driver_.world().config().gripper.max_width;
}

}  // namespace palpa::sim
