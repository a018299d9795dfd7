// The sd_notify(3) side of Type=notify: READY, STATUS, RELOADING, STOPPING, and the watchdog. All
// of it does nothing when palpad does not run under a service manager (NOTIFY_SOCKET unset).
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "palpa/asio.hpp"

namespace palpa::daemon {

class SystemdNotifier {
 public:
  explicit SystemdNotifier(asio::io_context& io);

  bool enabled() const { return enabled_; }
  void ready(std::string_view status);
  void status(std::string_view status);
  void reloading();
  void stopping(std::string_view status);

  // Sends WATCHDOG=1 from a timer at half of WATCHDOG_USEC, when the service manager asked for it.
  // A ping comes only from the event loop itself and only while every health check passes, so a
  // stuck loop or an unhealthy component gets the service restarted.
  void start_watchdog();
  void stop_watchdog();
  // Zero when the service manager wants no watchdog.
  std::chrono::microseconds watchdog_interval() const { return interval_; }
  void add_health_check(std::string name, std::function<bool()> healthy);

 private:
  void send(const std::string& message) const;
  void schedule();

  asio::steady_timer timer_;
  bool enabled_ = false;
  std::chrono::microseconds interval_{0};
  std::vector<std::pair<std::string, std::function<bool()>>> checks_;
  std::string last_status_;
  std::string failing_;  // the check that failed last, to log a change only once
  bool watchdog_running_ = false;
};

}  // namespace palpa::daemon
