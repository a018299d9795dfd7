// The command guard between the explorer and the FRI encoder: every joint command is finite, inside
// the configured joint limits (a margin inside the iiwa 7 R800's) and within one configured step of
// the last safe command, or exploration stops. Every position the guard takes as its reference
// (measured, commanded, interpolator) is checked the same way first. A rejected value is never
// clipped: the guard latches the reason with its detail and holds the last safe command until the
// daemon clears the stop.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "drivers/fri/messages.hpp"

namespace palpa::fri {

struct GuardConfig {
  // Joint position limits, rad: by default the iiwa 7 R800's ±170, ±120, ±170, ±120, ±170, ±120,
  // ±175 degrees; palpad narrows them by limits.joint_limit_margin_deg.
  JointArray upper_limit = iiwa7_limits();
  JointArray lower_limit = negated(iiwa7_limits());
  // rad/s per joint: the step allowed per command is speed × step_time.
  JointArray max_joint_speed = filled(0.5);
  // Seconds between two applied commands: the configured send period × receive multiplier, never
  // what a datagram claims (issue 16).
  double step_time = 0.001;
  // No controller address configured: the guard never takes a proposal, it only holds.
  bool monitor_only = false;

  static JointArray iiwa7_limits() noexcept;
  static JointArray negated(JointArray a) noexcept;
  static JointArray filled(double v) noexcept;
};

enum class GuardStop : std::uint8_t {
  kNone,
  kNotFinite,      // a NaN or infinite joint value
  kOutsideLimits,  // a joint beyond its position limit
  kStepTooLarge,   // a joint moving more than max_joint_speed × step time since the last command
  kProtocolFault,  // a monitoring message whose sendPeriod or receiveMultiplier is not configured
};
const char* to_string(GuardStop s) noexcept;

// Where the rejected value came from.
enum class GuardSource : std::uint8_t {
  kCommand,            // the explorer's proposal
  kMeasured,           // the controller's measured joint positions
  kCommanded,          // the controller's commanded joint positions
  kIpo,                // the controller's interpolator positions
  kSendPeriod,         // the monitoring message's sendPeriod, ms
  kReceiveMultiplier,  // the monitoring message's receiveMultiplier
};
const char* to_string(GuardSource s) noexcept;

// What stopped the guard: plain numbers, set on the cycle path, formatted off it by describe().
struct GuardStopDetail {
  GuardStop reason = GuardStop::kNone;
  GuardSource source = GuardSource::kCommand;
  std::uint8_t joint = 0;  // 0-based (A1 is 0); unused for a protocol fault
  double value = 0.0;      // the rejected value (rad; the step for kStepTooLarge; ms or count)
  double limit = 0.0;      // the limit it crossed (rad; the allowed step; the configured value)
};
// "A4 step 0.031 rad above the limit 0.0025 rad" (allocates: off the cycle path). Empty for none.
std::string describe(const GuardStopDetail& d);

class CommandGuard {
 public:
  // Throws std::invalid_argument for a configuration that cannot be used (start-up only).
  explicit CommandGuard(const GuardConfig& config);

  // While nothing is commanded (monitoring, COMMANDING_WAIT) the reference follows the robot; it is
  // what a hold sends and what the first command's step is measured from. A position that is not
  // finite or outside the limits is not taken: the guard stops (source says which input) and keeps
  // its last safe reference. Returns whether the position was taken.
  bool track(const JointArray& position, GuardSource source) noexcept;
  // Checks a position the session passes on without taking it as the reference (the commanded
  // positions a 1.x monitoring answer echoes): stops like track() when it is not safe.
  bool check(const JointArray& position, GuardSource source) noexcept;

  // The command to send this cycle: the proposal if it passes, otherwise (no proposal, stopped,
  // monitor-only, or a rejected proposal, which stops) the last safe command.
  const JointArray& apply(const std::optional<JointArray>& proposal) noexcept;

  // A protocol fault of the session (a sendPeriod or receiveMultiplier that is not the configured
  // one): stops with the received and the configured value.
  void protocol_fault(GuardSource source, double received, double configured) noexcept;

  bool stopped() const noexcept { return detail_.reason != GuardStop::kNone; }
  GuardStop stop_reason() const noexcept { return detail_.reason; }
  std::uint8_t stop_joint() const noexcept { return detail_.joint; }  // 0-based
  const GuardStopDetail& stop_detail() const noexcept { return detail_; }
  std::uint64_t held_cycles() const noexcept { return held_; }
  const JointArray& last_safe() const noexcept { return last_safe_; }
  // False until a safe position was tracked: before that there is nothing safe to hold.
  bool has_reference() const noexcept { return has_reference_; }
  bool monitor_only() const noexcept { return config_.monitor_only; }
  double max_step(std::size_t joint) const noexcept {
    return config_.max_joint_speed[joint] * config_.step_time;
  }
  const GuardConfig& config() const noexcept { return config_; }

  // The operator acknowledged the stop: commands are accepted again, from the current reference.
  void clear_stop() noexcept { detail_ = GuardStopDetail{}; }

 private:
  // The first unsafe joint of q (finite, inside the limits), or kNone.
  GuardStopDetail unsafe(const JointArray& q, GuardSource source) const noexcept;
  void stop(const GuardStopDetail& d) noexcept;

  GuardConfig config_;
  JointArray last_safe_{};
  bool has_reference_ = false;
  GuardStopDetail detail_;
  std::uint64_t held_ = 0;
};

}  // namespace palpa::fri
