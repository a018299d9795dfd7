#include "drivers/fri/command_guard.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "robot/kinematics.hpp"

namespace palpa::fri {

JointArray GuardConfig::iiwa7_limits() noexcept {
  JointArray limits{};
  for (std::size_t i = 0; i < kJointCount; ++i) {
    limits[i] = estimation::kJointLimitDeg[i] * std::numbers::pi / 180.0;
  }
  return limits;
}

JointArray GuardConfig::negated(JointArray a) noexcept {
  for (double& v : a) {
    v = -v;
  }
  return a;
}

const char* to_string(GuardStop s) noexcept {
  switch (s) {
    case GuardStop::kNone:
      return "none";
    case GuardStop::kNotFinite:
      return "joint command not finite";
    case GuardStop::kOutsideLimits:
      return "joint command outside the joint limits";
    case GuardStop::kStepTooLarge:
      return "joint command step above the speed limit";
  }
  return "?";
}

CommandGuard::CommandGuard(const GuardConfig& config) : config_(config) {
  if (!std::isfinite(config.max_joint_speed) || config.max_joint_speed <= 0.0) {
    throw std::invalid_argument("fri guard: max_joint_speed must be a positive number of rad/s");
  }
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (!std::isfinite(config.lower_limit[i]) || !std::isfinite(config.upper_limit[i]) ||
        config.lower_limit[i] >= config.upper_limit[i]) {
      throw std::invalid_argument("fri guard: joint " + std::to_string(i + 1) +
                                  ": limits must be finite, lower < upper");
    }
  }
}

const JointArray& CommandGuard::apply(const std::optional<JointArray>& proposal,
                                      double step_time) noexcept {
  if (stopped() || !proposal) {
    ++held_;
    return last_safe_;
  }
  const double max_step = config_.max_joint_speed * step_time;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const double q = (*proposal)[i];
    GuardStop reason = GuardStop::kNone;
    if (!std::isfinite(q)) {
      reason = GuardStop::kNotFinite;
    } else if (q < config_.lower_limit[i] || q > config_.upper_limit[i]) {
      reason = GuardStop::kOutsideLimits;
    } else if (!(std::fabs(q - last_safe_[i]) <= max_step)) {
      reason = GuardStop::kStepTooLarge;
    }
    if (reason != GuardStop::kNone) {
      stop_ = reason;
      stop_joint_ = static_cast<std::uint8_t>(i);
      ++held_;
      return last_safe_;
    }
  }
  last_safe_ = *proposal;
  return last_safe_;
}

}  // namespace palpa::fri
