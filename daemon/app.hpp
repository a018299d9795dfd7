// The palpad application: owns the one io_context and everything that runs on it. Later parts of
// the daemon (device sessions, the explorer, the store) become members here, register their
// JSON-RPC methods in `methods()`, their status in `status_board()`, their health in `notifier()`,
// and their reaction to SIGHUP and shutdown with on_reload()/on_stop().
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "daemon/api_server.hpp"
#include "daemon/json_rpc.hpp"
#include "daemon/realtime.hpp"
#include "daemon/systemd_notifier.hpp"
#include "palpa/asio.hpp"
#include "palpa/io_inbox.hpp"
#include "palpa/result.hpp"
#include "palpa/worker_thread.hpp"

namespace palpa::daemon {

// The `status` result, assembled from sections that components contribute.
class StatusBoard {
 public:
  // A top-level member of the result ("daemon", "explorer", ...). A second call replaces it.
  void set_section(std::string name, std::function<nlohmann::json()> provider);
  // A member of "devices" ("arm", "gripper", "finger1", ...).
  void set_device(std::string name, std::function<nlohmann::json()> provider);
  nlohmann::json snapshot() const;

 private:
  std::map<std::string, std::function<nlohmann::json()>> sections_;
  std::map<std::string, std::function<nlohmann::json()>> devices_;
};

struct AppOptions {
  std::optional<std::filesystem::path> socket;  // --socket: overrides api.socket
};

class App {
 public:
  App(Config config, AppOptions options = {});
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  // Real-time set-up, the socket, signal handling, READY=1. An error means palpad cannot run.
  Status start();
  // Runs the loop until SIGTERM/SIGINT or request_stop(); then drains it. Returns the exit code.
  int run();
  // Ends the loop cleanly: stop handlers, STOPPING=1, sockets closed.
  void request_stop(std::string_view reason);
  // Re-reads the configuration file (on the reload worker) and applies, back on the io thread,
  // what changes without touching device sessions.
  void reload();

  asio::io_context& io() { return io_; }
  // How the daemon's other threads hand work to the io thread (io_inbox.hpp: not asio::post).
  IoInbox& inbox() { return inbox_; }
  const Config& config() const { return config_; }
  MethodRegistry& methods() { return methods_; }
  ApiServer& api() { return *api_; }
  SystemdNotifier& notifier() { return notifier_; }
  StatusBoard& status_board() { return status_; }
  const RealtimeReport& realtime() const { return realtime_; }

  // Sends STATUS= (socket, each device's "state", the phase) to systemd; components call it when
  // their state changes.
  void refresh_status();

  // Called after a successful reload with the old and the new configuration.
  void on_reload(std::function<void(const Config& before, const Config& after)> handler);
  // Called by start() once the socket listens and before READY=1, in order of registration; an
  // error stops the start (devices that cannot be bound, a store that cannot be opened).
  void on_start(std::function<Status()> handler);
  // Called once when the daemon stops, before the socket closes, in reverse order of registration.
  void on_stop(std::function<void()> handler);

 private:
  void register_builtin_methods();
  void apply_reload(Config next);
  void wait_for_signal();
  std::string status_line() const;

  asio::io_context io_;
  IoInbox inbox_{io_};  // after io_, destroyed before it: the other threads are joined by then
  Config config_;
  AppOptions options_;
  MethodRegistry methods_;
  StatusBoard status_;
  SystemdNotifier notifier_;
  std::unique_ptr<ApiServer> api_;
  asio::signal_set signals_;
  RealtimeReport realtime_;
  std::chrono::steady_clock::time_point started_;
  std::vector<std::function<void(const Config&, const Config&)>> reload_handlers_;
  std::vector<std::function<Status()>> start_handlers_;
  std::vector<std::function<void()>> stop_handlers_;
  bool stopping_ = false;
  bool reloading_ = false;
  // Configuration re-reads (SIGHUP): file and model loading off the io thread. Declared last: it is
  // joined first, before the members its jobs' answers would use.
  WorkerThread reload_worker_;
};

}  // namespace palpa::daemon
