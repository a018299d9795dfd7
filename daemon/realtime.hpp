// Real-time set-up from configuration: SCHED_FIFO for the (single) event-loop thread and
// mlockall. Each is attempted when configured and its outcome reported with the reason when the
// kernel refuses; palpad runs on either way, and `status` shows what it got.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "config/config.hpp"

namespace palpa::daemon {

struct RealtimeOutcome {
  bool requested = false;
  bool ok = false;
  std::string message;  // what happened, with the reason when refused
};

struct RealtimeReport {
  RealtimeOutcome scheduling;
  RealtimeOutcome memory_lock;
  nlohmann::json to_json() const;
};

// Call before other threads exist: a thread created later inherits the policy.
RealtimeReport apply_realtime(const RealtimeConfig& config);

}  // namespace palpa::daemon
