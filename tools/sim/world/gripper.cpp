#include "tools/sim/world/gripper.hpp"

#include <algorithm>
#include <cmath>

namespace palpa::sim {

const char* to_string(GripperMode mode) {
  switch (mode) {
    case GripperMode::kIdle:
      return "idle";
    case GripperMode::kMoving:
      return "moving";
    case GripperMode::kBlocked:
      return "blocked";
    case GripperMode::kGrasping:
      return "grasping";
    case GripperMode::kHolding:
      return "holding";
    case GripperMode::kNoPartFound:
      return "no_part_found";
    case GripperMode::kPartLost:
      return "part_lost";
  }
  return "?";
}

Gripper::Gripper(const GripperSpec& spec, double width)
    : spec_(spec),
      width_(std::clamp(width, 0.0, spec.max_width)),
      acceleration_(spec.acceleration) {}

bool Gripper::moving() const {
  return mode_ == GripperMode::kMoving || mode_ == GripperMode::kGrasping;
}

void Gripper::move(double width, double speed) {
  target_ = std::clamp(width, 0.0, spec_.max_width);
  speed_ = std::clamp(std::abs(speed), 1e-4, spec_.max_speed);
  velocity_mode_ = false;
  mode_ = GripperMode::kMoving;
}

void Gripper::grasp(double speed, double give_up_width) {
  target_ = std::clamp(give_up_width, 0.0, spec_.max_width);
  speed_ = std::clamp(std::abs(speed), 1e-4, spec_.max_speed);
  velocity_mode_ = false;
  mode_ = GripperMode::kGrasping;
}

void Gripper::velocity(double speed) {
  move(speed > 0.0 ? spec_.max_width : 0.0, speed);
  velocity_mode_ = true;
}

void Gripper::set_acceleration(double acceleration) {
  acceleration_ = std::clamp(acceleration, 1e-3, 10.0);
}

void Gripper::release(double width, double speed) {
  move(width, speed);
}

void Gripper::stop() {
  velocity_ = 0.0;
  mode_ = GripperMode::kIdle;
}

void Gripper::set_force_limit(double force) {
  force_limit_ = std::clamp(force, 0.0, spec_.max_force);
}

void Gripper::set_width(double width) {
  velocity_ = 0.0;
  width_ = std::clamp(width, 0.0, spec_.max_width);
}

bool Gripper::drive_towards(double target, double speed, double dt) {
  const double error = target - width_;
  if (std::abs(error) <= speed * dt && std::abs(velocity_) <= acceleration_ * dt + speed) {
    width_ = target;
    velocity_ = 0.0;
    return true;
  }
  // Trapezoidal profile: the speed that still stops at the target, limited by the acceleration.
  const double braking = std::sqrt(2.0 * acceleration_ * std::abs(error));
  const double wanted = std::copysign(std::min(speed, braking), error);
  const double dv = std::clamp(wanted - velocity_, -acceleration_ * dt, acceleration_ * dt);
  velocity_ += dv;
  width_ += velocity_ * dt;
  return false;
}

void Gripper::step(double dt, const ContactModel* contact) {
  auto force_at = [&](double w) { return contact != nullptr ? contact->force_at_width(w) : 0.0; };
  switch (mode_) {
    case GripperMode::kMoving: {
      const bool closing = target_ < width_;
      const bool there = drive_towards(target_, speed_, dt);
      if (closing && contact != nullptr && force_at(width_) > force_limit_) {
        // Clamp on block: the motor gives in at the force limit.
        width_ = std::max(width_, contact->width_at_force(force_limit_));
        velocity_ = 0.0;
        mode_ = GripperMode::kBlocked;
      } else if (there) {
        // A velocity motion that runs into the end of the stroke counts as blocked (as the WSG).
        mode_ = velocity_mode_ ? GripperMode::kBlocked : GripperMode::kIdle;
      }
      break;
    }
    case GripperMode::kGrasping:
      if (contact != nullptr && force_at(width_) > 0.0) {
        mode_ = GripperMode::kHolding;
      } else if (drive_towards(target_, speed_, dt)) {
        mode_ = GripperMode::kNoPartFound;
      }
      break;
    case GripperMode::kHolding:
      if (contact == nullptr) {
        mode_ = GripperMode::kPartLost;
        velocity_ = 0.0;
        break;
      } else {
        // Force control: the width relaxes towards the one where the grip equals the limit.
        const double goal = contact->width_at_force(force_limit_);
        const double rate =
            std::clamp((goal - width_) / spec_.force_time_constant, -speed_, speed_);
        velocity_ = rate;
        width_ += rate * dt;
      }
      break;
    case GripperMode::kIdle:
    case GripperMode::kBlocked:
    case GripperMode::kNoPartFound:
    case GripperMode::kPartLost:
      velocity_ = 0.0;
      break;
  }
  width_ = std::clamp(width_, 0.0, spec_.max_width);
  force_ = force_at(width_);
}

}  // namespace palpa::sim
