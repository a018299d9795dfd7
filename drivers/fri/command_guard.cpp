// The command guard (command_guard.hpp): the checks on every position that can reach a command, and
// the text of a stop, formatted off the cycle path.
#include "drivers/fri/command_guard.hpp"

#include <cmath>
#include <cstdio>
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

JointArray GuardConfig::filled(double v) noexcept {
  JointArray a{};
  a.fill(v);
  return a;
}

const char* to_string(GuardStop s) noexcept {
  switch (s) {
    case GuardStop::kNone:
      return "none";
    case GuardStop::kNotFinite:
      return "joint value not finite";
    case GuardStop::kOutsideLimits:
      return "joint value outside the joint limits";
    case GuardStop::kStepTooLarge:
      return "joint command step above the speed limit";
    case GuardStop::kProtocolFault:
      return "monitoring message disagrees with the configuration";
  }
  return "?";
}

const char* to_string(GuardSource s) noexcept {
  switch (s) {
    case GuardSource::kCommand:
      return "command";
    case GuardSource::kMeasured:
      return "measured position";
    case GuardSource::kCommanded:
      return "commanded position";
    case GuardSource::kIpo:
      return "interpolator position";
    case GuardSource::kSendPeriod:
      return "sendPeriod";
    case GuardSource::kReceiveMultiplier:
      return "receiveMultiplier";
  }
  return "?";
}

std::string describe(const GuardStopDetail& d) {
  char text[160];
  const int joint = d.joint + 1;  // A1…A7
  const char* source = to_string(d.source);
  switch (d.reason) {
    case GuardStop::kNone:
      return {};
    case GuardStop::kNotFinite:
      std::snprintf(text, sizeof text, "A%d %s not finite (%g)", joint, source, d.value);
      break;
    case GuardStop::kOutsideLimits:
      std::snprintf(text, sizeof text, "A%d %s %.4g rad %s the limit %.4g rad", joint, source,
                    d.value, d.value > d.limit ? "above" : "below", d.limit);
      break;
    case GuardStop::kStepTooLarge:
      std::snprintf(text, sizeof text, "A%d step %.3g rad above the limit %.3g rad", joint, d.value,
                    d.limit);
      break;
    case GuardStop::kProtocolFault:
      std::snprintf(text, sizeof text, "monitoring message %s %g, configured %g", source, d.value,
                    d.limit);
      break;
  }
  return text;
}

CommandGuard::CommandGuard(const GuardConfig& config) : config_(config) {
  if (!std::isfinite(config.step_time) || config.step_time <= 0.0) {
    throw std::invalid_argument("fri guard: step_time must be a positive number of seconds");
  }
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const std::string joint = "fri guard: joint " + std::to_string(i + 1);
    if (!std::isfinite(config.max_joint_speed[i]) || config.max_joint_speed[i] <= 0.0) {
      throw std::invalid_argument(joint + ": max_joint_speed must be a positive number of rad/s");
    }
    if (!std::isfinite(config.lower_limit[i]) || !std::isfinite(config.upper_limit[i]) ||
        config.lower_limit[i] >= config.upper_limit[i]) {
      throw std::invalid_argument(joint + ": limits must be finite, lower < upper");
    }
  }
}

GuardStopDetail CommandGuard::unsafe(const JointArray& q, GuardSource source) const noexcept {
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const auto joint = static_cast<std::uint8_t>(i);
    if (!std::isfinite(q[i])) {
      return {GuardStop::kNotFinite, source, joint, q[i], 0.0};
    }
    if (q[i] > config_.upper_limit[i]) {
      return {GuardStop::kOutsideLimits, source, joint, q[i], config_.upper_limit[i]};
    }
    if (q[i] < config_.lower_limit[i]) {
      return {GuardStop::kOutsideLimits, source, joint, q[i], config_.lower_limit[i]};
    }
  }
  return {};
}

void CommandGuard::stop(const GuardStopDetail& d) noexcept {
  if (!stopped()) {  // the first reason is the one reported
    detail_ = d;
  }
}

bool CommandGuard::check(const JointArray& position, GuardSource source) noexcept {
  const GuardStopDetail d = unsafe(position, source);
  if (d.reason != GuardStop::kNone) {
    stop(d);
    return false;
  }
  return true;
}

bool CommandGuard::track(const JointArray& position, GuardSource source) noexcept {
  if (!check(position, source)) {
    return false;
  }
  last_safe_ = position;
  has_reference_ = true;
  return true;
}

void CommandGuard::protocol_fault(GuardSource source, double received, double configured) noexcept {
  stop({GuardStop::kProtocolFault, source, 0, received, configured});
}

const JointArray& CommandGuard::apply(const std::optional<JointArray>& proposal) noexcept {
  if (stopped() || !proposal || config_.monitor_only || !has_reference_) {
    ++held_;
    return last_safe_;
  }
  GuardStopDetail d = unsafe(*proposal, GuardSource::kCommand);
  for (std::size_t i = 0; d.reason == GuardStop::kNone && i < kJointCount; ++i) {
    const double step = std::fabs((*proposal)[i] - last_safe_[i]);
    if (!(step <= max_step(i))) {
      d = {GuardStop::kStepTooLarge, GuardSource::kCommand, static_cast<std::uint8_t>(i), step,
           max_step(i)};
    }
  }
  if (d.reason != GuardStop::kNone) {
    stop(d);
    ++held_;
    return last_safe_;
  }
  last_safe_ = *proposal;
  return last_safe_;
}

}  // namespace palpa::fri
