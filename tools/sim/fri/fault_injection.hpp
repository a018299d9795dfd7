// palpa-sim's test hook on the FRI controller (`--fri-fault KIND`, docs/sim.md): once the client's
// commands have moved the arm, one monitoring message carries a fault that palpad's command guard
// must catch (issue 16) — a measured position that is not a number, or a send period that is not
// the configured one. A lab uses it to see its cell's safety chain end a run, as the tests do.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "drivers/fri/messages.hpp"

namespace palpa::sim::fri {

namespace pf = palpa::fri;

class ControllerEmulator;

enum class FriFault : std::uint8_t {
  kNanMeasured,  // A4's measured position NaN (a corrupted joint reading)
  kSendPeriod,   // sendPeriod one more than the configured one (the robot application changed)
};
// "nan-measured", "send-period"; nullopt for anything else.
std::optional<FriFault> parse_fri_fault(std::string_view name) noexcept;
// The names parse_fri_fault() takes, for the option's help and its error.
inline constexpr std::string_view kFriFaultNames = "nan-measured, send-period";

class FriFaultInjector {
 public:
  explicit FriFaultInjector(FriFault fault) noexcept : fault_(fault) {}

  // Every tick, before the message is built: arms the fault once commanding has moved any joint's
  // setpoint more than kMovedRad from where COMMANDING_ACTIVE began (a run, not the hold).
  void observe(const ControllerEmulator& controller) noexcept;
  // Just before encoding: puts the fault into the first message after arming, and only that one.
  void apply(pf::MonitoringMessage& m) noexcept;

  // The sequence counter of the message that carried the fault.
  std::optional<std::uint32_t> injected_sequence() const noexcept { return injected_; }

  static constexpr double kMovedRad = 1e-3;

 private:
  FriFault fault_;
  std::optional<pf::JointArray> active_start_;
  bool armed_ = false;
  std::optional<std::uint32_t> injected_;
};

}  // namespace palpa::sim::fri
