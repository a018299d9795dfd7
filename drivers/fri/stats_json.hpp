// The FRI cycle statistics as JSON for `palpactl status` and the socket API. Off the cycle path:
// this allocates.
#pragma once

#include <nlohmann/json.hpp>

#include "drivers/fri/cycle_stats.hpp"

namespace palpa::fri {

template <std::size_t N>
nlohmann::json to_json(const Histogram<N>& h) {
  return {{"count", h.count()},
          {"min_us", 1e-3 * static_cast<double>(h.min_ns())},
          {"mean_us", 1e-3 * h.mean_ns()},
          {"p50_us", 1e-3 * static_cast<double>(h.quantile_ns(0.5))},
          {"p99_us", 1e-3 * static_cast<double>(h.quantile_ns(0.99))},
          {"p999_us", 1e-3 * static_cast<double>(h.quantile_ns(0.999))},
          {"max_us", 1e-3 * static_cast<double>(h.max_ns())},
          {"bin_us", 1e-3 * static_cast<double>(h.bin_ns())}};
}

inline nlohmann::json to_json(const CycleStats& s) {
  nlohmann::json decode = nlohmann::json::object();
  for (std::size_t i = 0; i < kDecodeErrorCount; ++i) {
    if (s.decode_errors[i] != 0) {
      { decode[to_string(static_cast<DecodeError>(i))] = s.decode_errors[i]; }
    }
  }
  nlohmann::json j = {
      {"session_state", to_string(s.session_state)},
      {"quality", to_string(s.quality)},
      {"send_period_ms", s.send_period_ms},
      {"receive_multiplier", s.receive_multiplier},
      {"datagrams", s.datagrams},
      {"foreign_datagrams", s.foreign_datagrams},
      {"receive_errors", s.receive_errors},
      {"decode_errors", decode},
      {"cycles", s.cycles},
      {"idle_cycles", s.idle_cycles},
      {"replies", s.replies},
      {"send_errors", s.send_errors},
      {"commands_sent", s.commands_sent},
      {"sequence_gaps", s.sequence_gaps},
      {"lost_messages", s.lost_messages},
      {"missed_cycles", s.missed_cycles},
      {"late_handler", s.late_handler},
      {"late_arrival", s.late_arrival},
      {"late_pickup", s.late_pickup},
      {"late_pickup_busy", s.late_pickup_busy},
      {"missed_arrivals", s.missed_arrivals},
      {"read_first_turns", s.read_first_turns},
      {"read_first_exhausted", s.read_first_exhausted},
      {"protocol_faults", s.protocol_faults},
      {"monitor_only", s.monitor_only},
      {"period", to_json(s.period)},
      {"handler", to_json(s.handler)},
      {"pickup", to_json(s.pickup)},
      {"state_changes", s.state_changes},
      {"commanding_sessions", s.commanding_sessions},
      {"commanding_ended", s.commanding_ended},
      {"quality_drops", s.quality_drops},
      {"guard_stop", to_string(s.guard_stop)},
      {"guard_holds", s.guard_holds},
  };
  if (s.last_decode_error) {
    { j["last_decode_error"] = to_string(*s.last_decode_error); }
  }
  if (s.commanding_ended_to) {
    { j["commanding_ended_to"] = to_string(*s.commanding_ended_to); }
  }
  if (s.commanding_ended_quality) {
    { j["commanding_ended_quality"] = to_string(*s.commanding_ended_quality); }
  }
  if (s.guard_stop != GuardStop::kNone) {
    {
      j["guard_stop_joint"] = s.guard_stop_joint + 1;  // 1-based, like A1…A7
      j["guard_stop_detail"] = describe(s.guard_stop_detail);
    }
  }
  return j;
}

}  // namespace palpa::fri
