// palpa-sim's FRI fault injection (fault_injection.hpp).
#include "tools/sim/fri/fault_injection.hpp"

#include <cmath>
#include <limits>

#include "tools/sim/fri/controller_emulator.hpp"

namespace palpa::sim::fri {

std::optional<FriFault> parse_fri_fault(std::string_view name) noexcept {
  if (name == "nan-measured") {
    return FriFault::kNanMeasured;
  }
  if (name == "send-period") {
    return FriFault::kSendPeriod;
  }
  return std::nullopt;
}

void FriFaultInjector::observe(const ControllerEmulator& controller) noexcept {
  if (injected_ || armed_) {
    return;
  }
  if (controller.state() != pf::SessionState::kCommandingActive) {
    active_start_.reset();
    return;
  }
  if (!active_start_) {
    active_start_ = controller.setpoint();
    return;
  }
  for (std::size_t j = 0; j < pf::kJointCount; ++j) {
    if (std::fabs(controller.setpoint()[j] - (*active_start_)[j]) > kMovedRad) {
      armed_ = true;
      return;
    }
  }
}

void FriFaultInjector::apply(pf::MonitoringMessage& m) noexcept {
  if (!armed_ || injected_) {
    return;
  }
  switch (fault_) {
    case FriFault::kNanMeasured:
      if (!m.measured_joint_position) {
        return;  // nothing to corrupt in this message: the next one
      }
      (*m.measured_joint_position)[3] = std::numeric_limits<double>::quiet_NaN();
      break;
    case FriFault::kSendPeriod:
      if (!m.connection_info || !m.connection_info->send_period_ms) {
        return;
      }
      m.connection_info->send_period_ms = *m.connection_info->send_period_ms + 1;
      break;
  }
  injected_ = m.header.sequence;
}

}  // namespace palpa::sim::fri
