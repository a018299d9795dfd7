// palpad: the daemon. See README.md ("Running palpad") and docs/configuration.md.
#include <CLI/CLI.hpp>

#include <spdlog/spdlog.h>

#include <stdlib.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "capture/replay_session.hpp"
#include "config/config.hpp"
#include "daemon/app.hpp"
#include "daemon/cell/cell.hpp"
#include "daemon/cell/run_note.hpp"
#include "daemon/exploration/run_controller.hpp"
#include "daemon/logging.hpp"
#include "daemon/recognition_model.hpp"
#include "palpa/program_main.hpp"

namespace {

using namespace palpa;
using namespace palpa::daemon;

// Records more than this apart are brought this close for a paced replay: the idle time between
// the connection prologues and the run (docs/capture.md) holds nothing to replay.
constexpr auto kMaxPacedGap = std::chrono::seconds(1);

// palpad --config FILE --replay CAPTURE (interfaces.md): the explorer against the capture instead
// of the devices; the run's result on stdout; 0 when the replay followed the capture to its end
// and reproduced the recorded result (or the capture holds none: said on stderr), 1 with the first
// divergence, the first field of the result that differs, or why it stopped on stderr.
int run_replay(Config config, const std::string& capture_file, double speed) {
  char dir_template[] = "/tmp/palpad-replay.XXXXXX";
  if (::mkdtemp(dir_template) == nullptr) {
    std::cerr << "palpad: --replay: cannot create a temporary folder under /tmp\n";
    return 1;
  }
  const std::filesystem::path dir(dir_template);
  struct Cleanup {
    std::filesystem::path dir;
    ~Cleanup() {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  } cleanup{dir};
  // The run goes into a store of its own that goes with the replay; nothing is recorded.
  config.store.database = dir / "replay.db";
  config.store.capture = false;
  AppOptions options;
  options.socket = dir / "palpad.sock";

  const std::vector<capture::DeviceLink> links = capture_links(config);
  auto loaded = capture::load_capture(capture_file, {links});
  if (!loaded) {
    std::cerr << "palpad: " << loaded.error().describe() << "\n";
    return 1;
  }
  auto note = find_run_note(loaded->comments);
  if (!note) {
    std::cerr << "palpad: capture " << capture_file << ": " << note.error().message << "\n";
    return 1;
  }
  auto recorded = find_recorded_result(loaded->comments);
  if (!recorded) {
    std::cerr << "palpad: capture " << capture_file << ": " << recorded.error().message << "\n";
    return 1;
  }
  transport::ReplayOptions ro;
  ro.links = links;
  if (speed > 0.0) {
    ro.pacing = transport::Pacing::kRecorded;
    ro.speed = speed;
    auto shift = std::chrono::nanoseconds(0);
    for (std::size_t i = 1; i < loaded->records.size(); ++i) {
      const auto gap = loaded->records[i].time + shift - loaded->records[i - 1].time;
      if (gap > kMaxPacedGap) {
        shift -= gap - kMaxPacedGap;
      }
      loaded->records[i].time += shift;
    }
  }
  App app(std::move(config), options);
  auto replay = transport::open_replay(app.io(), std::move(*loaded), ro, capture_file);
  if (!replay) {
    std::cerr << "palpad: " << replay.error().describe() << "\n";
    return 1;
  }
  transport::ReplaySet handle = *replay;
  std::unique_ptr<RunController> controller;
  try {
    controller = std::make_unique<RunController>(app, handle);
  } catch (const ConfigError& e) {
    std::cerr << "palpad: " << e.what() << "\n";
    return 1;
  }
  app.on_start([&controller] { return controller->start(); });
  if (auto s = app.start(); !s) {
    std::cerr << "palpad: cannot start: " << s.error().message << "\n";
    return 1;
  }

  std::optional<nlohmann::json> result;
  std::optional<std::string> refused;
  bool settling = false;
  asio::steady_timer settle(app.io());
  auto check = [&] {
    if (handle.first_divergence()) {
      app.request_stop("replay diverged");
      return;
    }
    if ((result || refused) && (handle.finished() || !settling)) {
      if (handle.finished()) {
        app.request_stop("replay done");
        return;
      }
      // The run ended; what the capture still holds after it comes at once, or never.
      settling = true;
      settle.expires_after(std::chrono::seconds(2));
      settle.async_wait([&app](palpa::error_code ec) {
        if (!ec) {
          app.request_stop("replay done");
        }
      });
    }
    // The capture ended before the run did: the run ends when the FRI stream is missed
    // (fri.timeout_ms), and its result comes here then.
  };
  controller->replay_run(*note, Responder([&](RpcResult r) {
    if (r) {
      result = std::move(*r);
    } else {
      refused = r.error().message;
    }
    check();
  }));
  handle.on_end(check);
  (void)app.run();

  if (result) {
    std::cout << result->dump() << "\n";
  }
  if (auto d = handle.first_divergence()) {
    std::cerr << "palpad: replay diverged from " << capture_file << ": " << d->describe() << " ("
              << handle.progress().describe() << ")\n";
    return 1;
  }
  if (refused) {
    std::cerr << "palpad: replay of " << capture_file << ": " << *refused << "\n";
    return 1;
  }
  if (!handle.finished()) {
    std::cerr << "palpad: replay of " << capture_file
              << " stopped before the capture's end: " << handle.progress().describe() << "\n";
    return 1;
  }
  if (!result) {
    std::cerr << "palpad: replay of " << capture_file << ": the capture ended before the run did\n";
    return 1;
  }
  if (!*recorded) {
    std::cerr << "palpad: replay of " << capture_file
              << ": the capture holds no recorded result; the outcome was not checked\n";
    return 0;
  }
  if (auto d = compare_recorded_result(**recorded, *result)) {
    std::cerr << "palpad: replay of " << capture_file
              << ": the outcome differs from the recorded one: " << d->describe() << "\n";
    return 1;
  }
  std::cerr << "palpad: replay of " << capture_file << ": the outcome is the recorded one ("
            << (*recorded)->size() - 1 << " fields)\n";
  return 0;
}

}  // namespace

namespace {

int run_main(int argc, char** argv) {
  using namespace palpa::daemon;
  CLI::App cli{
      "palpad: the palpa daemon (KUKA FRI, WSG 50, fingertip sensors, JSON-RPC socket API)"};
  std::string config_file;
  std::string check_file;
  std::string socket;
  std::string replay_file;
  double speed = 0.0;
  cli.set_version_flag("--version", std::string("palpad ") + PALPA_VERSION);
  auto* run_opt = cli.add_option("--config", config_file, "run with this configuration file");
  auto* check_opt = cli.add_option("--check-config", check_file,
                                   "validate a configuration file and exit (0 valid, 1 not)");
  cli.add_option("--socket", socket, "API socket path, overriding api.socket")->needs(run_opt);
  auto* replay_opt =
      cli.add_option("--replay", replay_file,
                     "run the explorer against this capture (palpad's own, of a run) instead of "
                     "the devices, print the run's result and exit (0: the replay followed the "
                     "capture to its end, 1: it did not)")
          ->needs(run_opt);
  cli.add_option("--speed", speed,
                 "with --replay: pace by the recorded times, this many capture seconds per second "
                 "(default: as fast as possible)")
      ->needs(replay_opt)
      ->check(CLI::PositiveNumber);
  run_opt->excludes(check_opt);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = cli.exit(e);
    return rc == 0 ? 0 : 2;
  }

  if (!check_file.empty()) {
    try {
      const Config checked = load_config(check_file);
      // The model is loaded by the run finisher at start: ask the same loader.
      if (auto model = load_recognition_model(checked.recognition); !model) {
        throw ConfigError(model.error().message);
      }
    } catch (const ConfigError& e) {
      std::cerr << "palpad: " << check_file << ": " << e.what() << "\n";
      return 1;
    }
    std::cout << check_file << ": valid\n";
    return 0;
  }
  if (config_file.empty()) {
    std::cerr << "palpad: --config FILE or --check-config FILE is required (see --help)\n";
    return 2;
  }

  const LogStyle style = detect_log_style();
  setup_logging(style, LogLevel::kInfo);
  Config config;
  try {
    config = load_config(config_file);
  } catch (const ConfigError& e) {
    spdlog::critical("{}: {}", config_file, e.what());
    return 1;
  }
  set_log_level(config.logging.level);
  if (!replay_file.empty()) {
    const int rc = run_replay(std::move(config), replay_file, speed);
    flush_log();
    return rc;
  }
  AppOptions options;
  if (!socket.empty()) {
    options.socket = std::filesystem::absolute(socket).lexically_normal();
  }
  App app(std::move(config), options);
  std::unique_ptr<RunController> controller;
  try {
    controller = std::make_unique<RunController>(app);
  } catch (const ConfigError& e) {
    spdlog::critical("{}: {}", config_file, e.what());
    flush_log();
    return 1;
  }
  app.on_start([&controller] { return controller->start(); });
  if (auto s = app.start(); !s) {
    spdlog::critical("cannot start: {}", s.error().message);
    app.notifier().stopping("failed: " + s.error().message);
    flush_log();
    return 1;
  }
  return app.run();
}

}  // namespace

int main(int argc, char** argv) {
  return palpa::run_program("palpad", [&] { return run_main(argc, argv); });
}
