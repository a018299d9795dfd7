#include "tools/sim/wsg50/finger_model.hpp"

#include <algorithm>
#include <cmath>

namespace palpa::sim {
namespace {
constexpr double kMaxStep = 0.0005;  // s; integration step
constexpr double kArrive = 1e-7;     // m
}  // namespace

KinematicFingerModel::KinematicFingerModel(KinematicFingerConfig config)
    : config_(config), width_(std::clamp(config.initial_width, 0.0, config.stroke)) {}

void KinematicFingerModel::start(const MotionGoal& goal) {
  goal_ = goal;
  goal_.width = std::clamp(goal.width, 0.0, config_.stroke);
  goal_.acceleration = std::max(goal.acceleration, 1e-3);
  goal_.speed = goal.kind == MotionKind::kVelocity ? goal.speed : std::abs(goal.speed);
  held_force_ = 0;
  outcome_ = MotionOutcome::kRunning;
}

void KinematicFingerModel::halt() {
  speed_ = 0;
  if (outcome_ == MotionOutcome::kRunning) {
    outcome_ = MotionOutcome::kIdle;
  }
}

double KinematicFingerModel::contact_force(double width) const {
  if (!config_.part_width || width >= *config_.part_width) {
    return 0;
  }
  return config_.part_stiffness * (*config_.part_width - width);
}

FingerReading KinematicFingerModel::reading() const {
  return {width_, speed_, std::max(held_force_, contact_force(width_))};
}

void KinematicFingerModel::advance(double dt) {
  while (dt > 0) {
    const double h = std::min(dt, kMaxStep);
    step(h);
    dt -= h;
  }
}

void KinematicFingerModel::step(double dt) {
  if (outcome_ != MotionOutcome::kRunning) {
    return;
  }
  const double a = goal_.acceleration;
  double target = goal_.width;
  if (goal_.kind == MotionKind::kVelocity) {
    target = goal_.speed > 0 ? config_.stroke : 0.0;
  } else if (goal_.kind == MotionKind::kGrasp) {
    target = std::max(0.0, goal_.width - config_.no_part_margin);
  }
  const double cruise = std::abs(goal_.speed);
  const double dist = target - width_;
  const double dir = dist >= 0 ? 1.0 : -1.0;
  // Fastest speed from which the fingers can still stop at the target.
  const double brake = std::sqrt(2.0 * a * std::abs(dist));
  const double wanted = dir * std::min(cruise, brake);
  const double dv = std::clamp(wanted - speed_, -a * dt, a * dt);
  speed_ += dv;
  double next = width_ + speed_ * dt;
  const bool crossed = (dist >= 0 && next >= target) || (dist < 0 && next <= target);
  if (std::abs(dist) < kArrive || crossed) {
    next = target;
  }
  // Contact with the part while closing: stop where the spring force reaches the limit.
  if (config_.part_width && next < *config_.part_width && speed_ < 0) {
    const double limit_width = *config_.part_width - goal_.force_limit / config_.part_stiffness;
    if (next <= limit_width) {
      width_ = limit_width;
      speed_ = 0;
      held_force_ = goal_.kind == MotionKind::kGrasp ? goal_.force_limit : 0;
      outcome_ =
          goal_.kind == MotionKind::kGrasp ? MotionOutcome::kGripped : MotionOutcome::kBlocked;
      return;
    }
  }
  width_ = std::clamp(next, 0.0, config_.stroke);
  if (width_ == target) {
    speed_ = 0;
    if (goal_.kind == MotionKind::kGrasp) {
      outcome_ = MotionOutcome::kNoPart;
    } else if (goal_.kind == MotionKind::kVelocity) {
      outcome_ = MotionOutcome::kBlocked;  // ran into the end of the stroke
    } else {
      outcome_ = MotionOutcome::kReached;
    }
  }
}

}  // namespace palpa::sim
