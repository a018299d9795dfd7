// The command guard between the explorer and the FRI encoder: every joint command is finite, inside
// the iiwa 7 R800 joint limits and within one cycle's step of the last safe command, or exploration
// stops. A rejected command is never clipped: the guard latches the reason and holds the last safe
// command until the daemon clears the stop.
#pragma once

#include <cstdint>
#include <optional>

#include "drivers/fri/messages.hpp"

namespace palpa::fri {

struct GuardConfig {
  // Joint position limits, rad: the iiwa 7 R800's ±170, ±120, ±170, ±120, ±170, ±120, ±175 degrees.
  JointArray upper_limit = iiwa7_limits();
  JointArray lower_limit = negated(iiwa7_limits());
  double max_joint_speed =
      0.5;  // rad/s, every joint: the step allowed per command is speed × step time

  static JointArray iiwa7_limits() noexcept;
  static JointArray negated(JointArray a) noexcept;
};

enum class GuardStop : std::uint8_t {
  kNone,
  kNotFinite,      // a NaN or infinite joint value
  kOutsideLimits,  // a joint beyond its position limit
  kStepTooLarge,   // a joint moving more than max_joint_speed × step time since the last command
};
const char* to_string(GuardStop s) noexcept;

class CommandGuard {
 public:
  // Throws std::invalid_argument for a configuration that cannot be used (start-up only).
  explicit CommandGuard(const GuardConfig& config);

  // While nothing is commanded (monitoring, COMMANDING_WAIT) the reference follows the robot; it is
  // what a hold sends and what the first command's step is measured from.
  void track(const JointArray& position) noexcept { last_safe_ = position; }

  // The command to send this cycle: the proposal if it passes, otherwise (no proposal, stopped, or
  // a rejected proposal, which stops) the last safe command. step_time: seconds between commands.
  const JointArray& apply(const std::optional<JointArray>& proposal, double step_time) noexcept;

  bool stopped() const noexcept { return stop_ != GuardStop::kNone; }
  GuardStop stop_reason() const noexcept { return stop_; }
  std::uint8_t stop_joint() const noexcept {
    return stop_joint_;
  }  // 0-based joint of the rejection
  std::uint64_t held_cycles() const noexcept { return held_; }
  const JointArray& last_safe() const noexcept { return last_safe_; }

  // The daemon restarts exploration: commands are accepted again, from the current reference.
  void clear_stop() noexcept { stop_ = GuardStop::kNone; }

 private:
  GuardConfig config_;
  JointArray last_safe_{};
  GuardStop stop_ = GuardStop::kNone;
  std::uint8_t stop_joint_ = 0;
  std::uint64_t held_ = 0;
};

}  // namespace palpa::fri
