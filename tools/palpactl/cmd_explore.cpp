// palpactl explore [--label NAME] [--phases LIST] and palpactl abort: run an exploration on palpad,
// showing its progress, and stop one safely. run_with_progress (run_call.hpp) is the run with its
// live view and Ctrl-C, shared with `palpactl calibrate pads`.
//
// Ctrl-C during `explore` asks palpad to abort the run (the arm stops, the run is kept as aborted)
// and still prints the result; a second Ctrl-C leaves at once.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tools/palpactl/command.hpp"
#include "tools/palpactl/daemon_call.hpp"
#include "tools/palpactl/json_field.hpp"
#include "tools/palpactl/progress_view.hpp"
#include "tools/palpactl/run_call.hpp"
#include "tools/palpactl/run_text.hpp"

namespace palpactl {
namespace {

using nlohmann::json;

// What the SIGINT handler needs, prepared before it can run (it may only make system calls).
sockaddr_un g_abort_address{};
socklen_t g_abort_address_size = 0;
constexpr char kAbortLine[] =
    R"json({"jsonrpc":"2.0","id":1,"method":"abort","params":{"reason":"interrupted (Ctrl-C in palpactl explore)"}})json"
    "\n";
volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void on_sigint(int) {
  if (g_interrupted != 0) {
    std::signal(SIGINT, SIG_DFL);
    std::raise(SIGINT);
    return;
  }
  g_interrupted = 1;
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return;
  }
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&g_abort_address), g_abort_address_size) ==
      0) {
    const ssize_t written = ::write(fd, kAbortLine, sizeof kAbortLine - 1);
    (void)written;
  }
  ::close(fd);
}

void arm_sigint(const std::string& socket_path) {
  if (socket_path.size() >= sizeof g_abort_address.sun_path) {
    return;
  }
  g_abort_address.sun_family = AF_UNIX;
  std::memcpy(g_abort_address.sun_path, socket_path.c_str(), socket_path.size() + 1);
  g_abort_address_size =
      static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + socket_path.size() + 1);
  struct sigaction action {};
  action.sa_handler = on_sigint;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) {
      out.push_back(item);
    }
  }
  return out;
}

}  // namespace

int run_with_progress(const GlobalOptions& global, const std::string& method,
                      const nlohmann::json& params, std::chrono::milliseconds timeout,
                      const std::function<void(std::ostream&, const nlohmann::json&)>& print) {
  ProgressView printer(std::cout, ::isatty(STDOUT_FILENO) == 1);
  DaemonCall call{.method = method, .params = params, .timeout = timeout};
  call.before = [&global, &printer](RpcClient& client) -> int {
    if (!global.json) {
      if (auto s = client.call("subscribe"); !s) {
        return report("subscribe", s.error());
      }
      client.on_notification([&printer](const Notification& n) {
        printer.show(n.method, n.params, ProgressView::Clock::now());
      });
    }
    arm_sigint(global.socket);
    return kOk;
  };
  call.after = [&printer] { printer.end_line(); };
  return call_palpad(global, call, [&global, &print](const json& result) {
    if (global.json) {
      std::cout << result.dump() << "\n";
    } else {
      print(std::cout, result);
    }
    return run_exit_code(result);
  });
}

namespace {

struct ExploreOptions {
  std::string label;
  std::string phases;
  double timeout_min = 60.0;
  bool no_wait = false;
};

std::function<int()> setup_explore(CLI::App& app, const GlobalOptions& global) {
  auto opts = std::make_shared<ExploreOptions>();
  app.description("run an exploration: progress per phase, then the estimates");
  app.add_option("--label", opts->label, "the object's name, stored with the run (training data)");
  app.add_option("--phases", opts->phases,
                 "comma-separated phases, e.g. contact,rotate (default: the configured ones)");
  app.add_option("--timeout-min", opts->timeout_min, "give up waiting for the result after this")
      ->check(CLI::PositiveNumber);
  app.add_flag("--no-wait", opts->no_wait,
               "refuse at once if a device is still coming up (default: palpad waits up to "
               "explorer.cell_wait_ms, showing what for)");
  return [opts, &global]() -> int {
    json params = json::object();
    if (opts->no_wait) {
      params["wait"] = false;
    }
    if (!opts->label.empty()) {
      params["label"] = opts->label;
    }
    if (!opts->phases.empty()) {
      params["phases"] = split_list(opts->phases);
    }
    return run_with_progress(
        global, "explore", params,
        std::chrono::milliseconds(static_cast<long long>(opts->timeout_min * 60e3)),
        [](std::ostream& out, const json& result) { print_run_result(out, result); });
  };
}

std::function<int()> setup_abort(CLI::App& app, const GlobalOptions& global) {
  app.description("stop the running exploration safely (the run is kept, as aborted)");
  return [&global]() -> int {
    return call_palpad(
        global, {.method = "abort", .params = json{{"reason", "requested with palpactl abort"}}},
        json_or(global, [](std::ostream& out, const json& result) {
          out << "run " << result.value("run_id", json()).dump() << ": abort requested\n";
        }));
  };
}

}  // namespace
}  // namespace palpactl

PALPACTL_COMMAND("explore", palpactl::setup_explore);
PALPACTL_COMMAND("abort", palpactl::setup_abort);
