// The FRI stream watchdog (stream_watchdog.hpp).
#include "daemon/exploration/stream_watchdog.hpp"

namespace palpa::daemon {

StreamWatchdog::StreamWatchdog(asio::io_context& io, std::chrono::milliseconds timeout,
                               std::function<std::uint64_t()> cycles,
                               std::function<void()> on_silent)
    : timer_(io), timeout_(timeout), cycles_(std::move(cycles)), on_silent_(std::move(on_silent)) {}

void StreamWatchdog::start() {
  timer_.expires_after(timeout_);
  timer_.async_wait([this](error_code ec) {
    if (ec) {
      return;
    }
    const std::uint64_t cycles = cycles_();
    silent_ = cycles == cycles_at_last_look_;
    cycles_at_last_look_ = cycles;
    if (silent_) {
      on_silent_();
    }
    start();
  });
}

void StreamWatchdog::cancel() {
  timer_.cancel();
}

}  // namespace palpa::daemon
