// Timing statistics of the FRI cycle: always on, constant memory, updated in the receive handler
// without allocating. A snapshot (a plain copy) is what the daemon reports in `palpactl status` and
// the socket API (to_json in stats_json.hpp); warnings are rate-limited by LatenessWarnings, which
// whoever polls the snapshot runs off the cycle path.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <optional>

#include "drivers/fri/codec.hpp"
#include "drivers/fri/command_guard.hpp"
#include "drivers/fri/messages.hpp"

namespace palpa::fri {

// Linear bins of bin_ns nanoseconds from 0, the last bin collecting everything above.
template <std::size_t N>
class Histogram {
 public:
  explicit constexpr Histogram(std::int64_t bin_ns) : bin_ns_(bin_ns) {}

  void add(std::int64_t ns) noexcept {
    const std::int64_t v = std::max<std::int64_t>(ns, 0);
    const auto bin = static_cast<std::size_t>(
        std::min<std::int64_t>(v / bin_ns_, static_cast<std::int64_t>(N - 1)));
    ++bins_[bin];
    ++count_;
    sum_ns_ += v;
    max_ns_ = std::max(max_ns_, v);
    min_ns_ = count_ == 1 ? v : std::min(min_ns_, v);
  }

  // Upper edge of the bin holding quantile q (0..1), or the maximum when it falls in the last bin.
  std::int64_t quantile_ns(double q) const noexcept {
    if (count_ == 0) {
      {
        {
          {
            {
              {
                {
                  {
                    {
                      {
                        {
                          {
                            {
                              {
                                {
                                  {
                                    {
                                      {
                                        {
                                          {
                                            { return 0; }
                                          }
                                        }
                                      }
                                    }
                                  }
                                }
                              }
                            }
                          }
                        }
                      }
                    }
                  }
                }
              }
            }
          }
        }
      }
    }
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < N; ++i) {
      seen += bins_[i];
      if (seen > rank) {
        {
          {
            {
              {
                {
                  {
                    {
                      {
                        {
                          {
                            {
                              {
                                {
                                  {
                                    {
                                      {
                                        {
                                          {
                                            {
                                              {
                                                return i + 1 == N
                                                           ? max_ns_
                                                           : std::min(
                                                                 static_cast<std::int64_t>(i + 1) *
                                                                     bin_ns_,
                                                                 max_ns_);
                                              }
                                            }
                                          }
                                        }
                                      }
                                    }
                                  }
                                }
                              }
                            }
                          }
                        }
                      }
                    }
                  }
                }
              }
            }
          }
        }
      }
    }
    return max_ns_;
  }

  std::uint64_t count() const noexcept { return count_; }
  std::int64_t max_ns() const noexcept { return max_ns_; }
  std::int64_t min_ns() const noexcept { return min_ns_; }
  double mean_ns() const noexcept {
    return count_ ? static_cast<double>(sum_ns_) / static_cast<double>(count_) : 0.0;
  }
  std::int64_t bin_ns() const noexcept { return bin_ns_; }
  const std::array<std::uint64_t, N>& bins() const noexcept { return bins_; }

 private:
  std::int64_t bin_ns_;
  std::array<std::uint64_t, N> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t sum_ns_ = 0;
  std::int64_t max_ns_ = 0;
  std::int64_t min_ns_ = 0;
};

using PeriodHistogram = Histogram<1000>;   // 20 µs bins up to 20 ms
using HandlerHistogram = Histogram<1000>;  // 1 µs bins up to 1 ms

struct CycleStats {
  // Every datagram the socket delivered, and what became of it.
  std::uint64_t datagrams = 0;
  std::uint64_t foreign_datagrams = 0;  // not from the configured controller: dropped
  std::uint64_t receive_errors = 0;
  std::array<std::uint64_t, kDecodeErrorCount> decode_errors{};  // by DecodeError
  std::optional<DecodeError> last_decode_error;

  // Monitoring messages and answers.
  std::uint64_t cycles = 0;       // decoded monitoring messages
  std::uint64_t idle_cycles = 0;  // IDLE: nothing sent (§3.7)
  std::uint64_t replies = 0;      // command messages sent
  std::uint64_t send_errors = 0;
  std::uint64_t commands_sent = 0;  // replies in COMMANDING_ACTIVE (explorer or hold)
  std::uint64_t sequence_gaps = 0;  // monitoring sequenceCounter not previous + 1
  std::uint64_t lost_messages = 0;  // monitoring messages skipped by those gaps
  std::uint64_t missed_cycles = 0;  // send periods without any monitoring message
  std::uint64_t late_handler = 0;   // receive → send above margin × send period
  std::uint64_t late_arrival = 0;   // message interval above (1 + margin) × send period
  // Kernel arrival → the handler's start (SIOCGSTAMPNS) above margin × send period: the io thread
  // was late to pick the message up. Apart from late_arrival, which a late controller causes too.
  std::uint64_t late_pickup = 0;
  // Of late_pickup, those where this thread had been running (other handlers: palpa's own work,
  // such as the socket's clients) for at least half the wait since it last finished a cycle, by
  // its CPU clock. The rest it was not running: held off by the machine (a thread of higher
  // priority, an interrupt, the hypervisor), not by palpa's work. A hypervisor that reports no
  // steal time leaves its stalls of a running thread on that thread's clock: counted here.
  std::uint64_t late_pickup_busy = 0;
  // Send periods in which no datagram reached palpa's socket, by the kernel's receive stamps
  // (intervals of ≥ 1.5 configured periods, rounded, as missed_cycles): the controller's or the
  // network's share of missed_cycles. What missed_cycles counts beyond it, palpa picked up late.
  std::uint64_t missed_arrivals = 0;
  // Device bytes that came ahead of a datagram, read first (ClientSession::ReadFirst): the turns
  // the io thread was given for them, and the datagrams handled with some still waiting after
  // kReadFirstTurns (a device sending faster than it is read).
  std::uint64_t read_first_turns = 0;
  std::uint64_t read_first_exhausted = 0;
  // Non-IDLE monitoring messages whose sendPeriod or receiveMultiplier is not the configured one:
  // each stops the guard (the robot application changed under palpa).
  std::uint64_t protocol_faults = 0;

  PeriodHistogram period{20'000};
  HandlerHistogram handler{1'000};
  HandlerHistogram pickup{1'000};  // kernel arrival → handler start, when the kernel stamps it

  // What the controller reports, and what the client did about it.
  SessionState session_state = SessionState::kIdle;
  Quality quality = Quality::kPoor;
  std::uint32_t send_period_ms = 0;
  std::uint32_t receive_multiplier = 0;
  std::uint64_t state_changes = 0;
  std::uint64_t commanding_sessions = 0;  // entries into COMMANDING_ACTIVE
  std::uint64_t commanding_ended = 0;     // exits from COMMANDING_ACTIVE (motion ended or aborted)
  std::optional<SessionState> commanding_ended_to;  // the state it was left for, last time
  std::optional<Quality> commanding_ended_quality;  // and the quality then (POOR: the controller
                                                    // ended commanding because the link was bad)
  std::uint64_t quality_drops = 0;                  // changes to a lower quality
  GuardStop guard_stop = GuardStop::kNone;
  std::uint8_t guard_stop_joint = 0;
  GuardStopDetail guard_stop_detail;
  std::uint64_t guard_holds = 0;
  bool monitor_only = false;  // no controller address: never commands
};

// Rate-limited lateness warnings: at most one per interval, and only when one of the lateness
// counters moved since the last warning. Run by whoever polls the statistics, off the cycle path.
class LatenessWarnings {
 public:
  struct Warning {
    std::uint64_t late_handler = 0;  // new since the last warning
    std::uint64_t late_arrival = 0;
    std::uint64_t missed_cycles = 0;
    std::uint64_t sequence_gaps = 0;
    std::uint64_t suppressed_polls = 0;  // polls with news that were held back by the rate limit
  };

  explicit LatenessWarnings(std::chrono::steady_clock::duration interval = std::chrono::seconds(10))
      : interval_(interval) {}

  std::optional<Warning> poll(const CycleStats& s,
                              std::chrono::steady_clock::time_point now) noexcept {
    const Warning delta{
        s.late_handler - reported_.late_handler, s.late_arrival - reported_.late_arrival,
        s.missed_cycles - reported_.missed_cycles, s.sequence_gaps - reported_.sequence_gaps, 0};
    if (delta.late_handler == 0 && delta.late_arrival == 0 && delta.missed_cycles == 0 &&
        delta.sequence_gaps == 0) {
      return std::nullopt;
    }
    if (last_ && now - *last_ < interval_) {
      ++suppressed_;
      return std::nullopt;
    }
    last_ = now;
    reported_ = {s.late_handler, s.late_arrival, s.missed_cycles, s.sequence_gaps, 0};
    Warning w = delta;
    w.suppressed_polls = suppressed_;
    suppressed_ = 0;
    return w;
  }

 private:
  std::chrono::steady_clock::duration interval_;
  std::optional<std::chrono::steady_clock::time_point> last_;
  Warning reported_;
  std::uint64_t suppressed_ = 0;
};

}  // namespace palpa::fri
