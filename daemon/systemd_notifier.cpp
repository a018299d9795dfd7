#include "daemon/systemd_notifier.hpp"

#include <systemd/sd-daemon.h>

#include <spdlog/spdlog.h>

#include <cstdlib>
#include <cstring>

#include "palpa/errno_text.hpp"

namespace palpa::daemon {

SystemdNotifier::SystemdNotifier(asio::io_context& io) : timer_(io) {
  // constructed at start, before palpad starts a thread.
  // NOLINTNEXTLINE(concurrency-mt-unsafe)
  const char* socket = std::getenv("NOTIFY_SOCKET");
  enabled_ = socket != nullptr && *socket != '\0';
  std::uint64_t usec = 0;
  // WATCHDOG_PID, when set, must be ours (sd_watchdog_enabled checks it).
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    interval_ = std::chrono::microseconds(usec / 2);
  }
}

void SystemdNotifier::send(const std::string& message) const {
  if (!enabled_) {
    return;
  }
  const int rc = sd_notify(0, message.c_str());
  if (rc < 0) {
    spdlog::warn("systemd: sd_notify failed: {}", palpa::errno_text(-rc));
  }
}

void SystemdNotifier::ready(std::string_view status) {
  last_status_ = status;
  send("READY=1\nSTATUS=" + std::string(status));
}

void SystemdNotifier::status(std::string_view status) {
  if (status == last_status_) {
    return;
  }
  last_status_ = status;
  send("STATUS=" + std::string(status));
}

void SystemdNotifier::reloading() {
  send("RELOADING=1");
}

void SystemdNotifier::stopping(std::string_view status) {
  last_status_ = status;
  send("STOPPING=1\nSTATUS=" + std::string(status));
}

void SystemdNotifier::add_health_check(std::string name, std::function<bool()> healthy) {
  checks_.emplace_back(std::move(name), std::move(healthy));
}

void SystemdNotifier::start_watchdog() {
  if (!enabled_ || interval_.count() == 0 || watchdog_running_) {
    return;
  }
  watchdog_running_ = true;
  spdlog::info("systemd: watchdog on, pinging every {} ms", interval_.count() / 1000);
  send("WATCHDOG=1");
  schedule();
}

void SystemdNotifier::stop_watchdog() {
  watchdog_running_ = false;
  timer_.cancel();
}

void SystemdNotifier::schedule() {
  timer_.expires_after(interval_);
  timer_.async_wait([this](error_code ec) {
    if (ec || !watchdog_running_) {
      return;
    }
    std::string failing;
    for (const auto& [name, healthy] : checks_) {
      if (!healthy()) {
        failing = name;
        break;
      }
    }
    if (failing != failing_) {
      if (failing.empty()) {
        spdlog::info("systemd: {} healthy again, watchdog pings resumed", failing_);
      } else {
        spdlog::error("systemd: {} unhealthy, watchdog pings withheld", failing);
      }
      failing_ = failing;
    }
    if (failing.empty()) {
      send("WATCHDOG=1");
    }
    schedule();
  });
}

}  // namespace palpa::daemon
