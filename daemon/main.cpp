// palpad: the daemon. See README.md ("Running palpad") and docs/configuration.md.
#include <CLI/CLI.hpp>

#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "daemon/app.hpp"
#include "daemon/config.hpp"
#include "daemon/exploration/exploration_service.hpp"
#include "daemon/logging.hpp"

int main(int argc, char** argv) {
  using namespace palpa::daemon;
  CLI::App cli{
      "palpad: the palpa daemon (KUKA FRI, WSG 50, fingertip sensors, JSON-RPC socket API)"};
  std::string config_file;
  std::string check_file;
  std::string socket;
  cli.set_version_flag("--version", std::string("palpad ") + PALPA_VERSION);
  auto* run_opt = cli.add_option("--config", config_file, "run with this configuration file");
  auto* check_opt = cli.add_option("--check-config", check_file,
                                   "validate a configuration file and exit (0 valid, 1 not)");
  cli.add_option("--socket", socket, "API socket path, overriding api.socket")->needs(run_opt);
  run_opt->excludes(check_opt);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = cli.exit(e);
    return rc == 0 ? 0 : 2;
  }

  if (!check_file.empty()) {
    try {
      (void)load_config(check_file);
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
  setup_logging(style, LogLevel::info);
  Config config;
  try {
    config = load_config(config_file);
  } catch (const ConfigError& e) {
    spdlog::critical("{}: {}", config_file, e.what());
    return 1;
  }
  set_log_level(config.logging.level);
  AppOptions options;
  if (!socket.empty()) {
    options.socket = std::filesystem::absolute(socket).lexically_normal();
  }
  App app(std::move(config), options);
  std::unique_ptr<ExplorationService> service;
  try {
    service = std::make_unique<ExplorationService>(app);
  } catch (const ConfigError& e) {
    spdlog::critical("{}: {}", config_file, e.what());
    flush_log();
    return 1;
  }
  app.on_start([&service] { return service->start(); });
  if (auto s = app.start(); !s) {
    spdlog::critical("cannot start: {}", s.error().message);
    app.notifier().stopping("failed: " + s.error().message);
    flush_log();
    return 1;
  }
  return app.run();
}
