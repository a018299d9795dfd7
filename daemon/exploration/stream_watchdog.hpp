// The FRI stream watchdog: every fri.timeout_ms it looks whether a cycle came since its last look.
// Without a monitoring message there is no cycle, so the explorer cannot see a lost stream; the
// run controller ends the run when told (the controller stops the arm itself when its client goes
// quiet, protocols.md §3.7), and refuses `explore` while the stream is silent.
//
// Its own file, not the facade's: it is a timer and a decision of its own, not a socket method.
// io_context thread only.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>

#include "palpa/asio.hpp"

namespace palpa::daemon {

class StreamWatchdog {
 public:
  // `cycles` counts the FRI cycles so far; `on_silent` runs at each look that saw none since the
  // last.
  StreamWatchdog(asio::io_context& io, std::chrono::milliseconds timeout,
                 std::function<std::uint64_t()> cycles, std::function<void()> on_silent);
  void start();
  void cancel();
  // The latest look saw no cycle.
  bool silent() const { return silent_; }

 private:
  asio::steady_timer timer_;
  std::chrono::milliseconds timeout_;
  std::function<std::uint64_t()> cycles_;
  std::function<void()> on_silent_;
  std::uint64_t cycles_at_last_look_ = 0;
  bool silent_ = false;
};

}  // namespace palpa::daemon
