#include "daemon/app.hpp"

#include <unistd.h>

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <csignal>
#include <sstream>

#include "daemon/logging.hpp"
#include "daemon/recognition_model.hpp"

namespace palpa::daemon {

using nlohmann::json;

void StatusBoard::set_section(std::string name, std::function<json()> provider) {
  sections_[std::move(name)] = std::move(provider);
}

void StatusBoard::set_device(std::string name, std::function<json()> provider) {
  devices_[std::move(name)] = std::move(provider);
}

json StatusBoard::snapshot() const {
  json out = json::object();
  for (const auto& [name, provider] : sections_) {
    out[name] = provider();
  }
  json devices = json::object();
  for (const auto& [name, provider] : devices_) {
    devices[name] = provider();
  }
  out["devices"] = std::move(devices);
  return out;
}

namespace {

// The effective configuration, one log line per section (journald keeps a line as one entry).
std::vector<std::string> config_log_lines(const Config& config) {
  std::vector<std::string> lines;
  const YAML::Node root = YAML::Load(to_yaml(config));
  for (const auto& kv : root) {
    YAML::Emitter e;
    e.SetMapFormat(YAML::Flow);
    e.SetSeqFormat(YAML::Flow);
    e << kv.second;
    lines.push_back(kv.first.Scalar() + ": " + e.c_str());
  }
  return lines;
}

}  // namespace

App::App(Config config, AppOptions options)
    : config_(std::move(config)),
      options_(std::move(options)),
      notifier_(io_),
      signals_(io_, SIGTERM, SIGINT, SIGHUP),
      started_(std::chrono::steady_clock::now()) {
  // A client that closes its end must not kill the daemon; socket writes report EPIPE instead.
  std::signal(SIGPIPE, SIG_IGN);
  if (options_.socket) {
    config_.api.socket = *options_.socket;
  }
  register_builtin_methods();
}

App::~App() {
  if (api_) {
    api_->stop();
  }
}

void App::on_reload(std::function<void(const Config&, const Config&)> handler) {
  reload_handlers_.push_back(std::move(handler));
}

void App::on_start(std::function<Status()> handler) {
  start_handlers_.push_back(std::move(handler));
}

void App::on_stop(std::function<void()> handler) {
  stop_handlers_.push_back(std::move(handler));
}

void App::register_builtin_methods() {
  status_.set_section("daemon", [this] {
    const double uptime =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    return json{{"version", PALPA_VERSION},
                {"pid", static_cast<long>(::getpid())},
                {"uptime", uptime},
                {"config", config_.source.string()},
                {"socket", api_ ? api_->path().string() : std::string()},
                {"socket_activated", api_ && api_->socket_activated()},
                {"clients", api_ ? api_->client_count() : 0},
                {"log_level", to_string(config_.logging.level)},
                {"realtime", realtime_.to_json()},
                {"systemd",
                 {{"notify", notifier_.enabled()},
                  {"watchdog_interval",
                   static_cast<double>(notifier_.watchdog_interval().count()) * 1e-6}}}};
  });
  // No exploration runs until the explorer exists and starts one; it replaces this section.
  status_.set_section("phase", [] { return json("idle"); });
  // Both read only, and both callable from the slot kept for abort (api_server.hpp).
  const MethodAccess read_only = observer_access(true);
  methods_.register_method(
      "status",
      [this](const json& params, const CallContext&) -> RpcResult {
        if (auto ok = expect_no_params("status", params); !ok) {
          return fail(ok.error());
        }
        return status_.snapshot();
      },
      read_only);
  methods_.register_method(
      "version",
      [this](const json& params, const CallContext& ctx) -> RpcResult {
        if (auto ok = expect_no_params("version", params); !ok) {
          return fail(ok.error());
        }
        return json{{"name", "palpad"},
                    {"version", PALPA_VERSION},
                    {"methods", methods_.names()},
                    {"role", to_string(ctx.role)},
                    {"role_methods", methods_.names_for(ctx.role)}};
      },
      read_only);
}

std::string App::status_line() const {
  const json s = status_.snapshot();
  std::string devices;
  for (const auto& [name, d] : s["devices"].items()) {
    devices += (devices.empty() ? "" : ", ") + name;
    if (d.is_object() && d.contains("state") && d["state"].is_string()) {
      devices += " " + d["state"].get<std::string>();
    }
  }
  std::string phase = s["phase"].is_string() ? s["phase"].get<std::string>() : s["phase"].dump();
  return "listening on " + (api_ ? api_->path().string() : config_.api.socket.string()) +
         "; devices: " + (devices.empty() ? std::string("none") : devices) + "; phase: " + phase;
}

void App::refresh_status() {
  notifier_.status(status_line());
}

Status App::start() {
  spdlog::info("palpad {} starting (pid {}), configuration {}", PALPA_VERSION, ::getpid(),
               config_.source.empty() ? std::string("(text)") : config_.source.string());
  for (const auto& line : config_log_lines(config_)) {
    spdlog::info("config {}", line);
  }
  realtime_ = apply_realtime(config_.realtime);
  for (const RealtimeOutcome* o : {&realtime_.scheduling, &realtime_.memory_lock}) {
    if (o->requested && !o->ok) {
      spdlog::error("real-time: {}", o->message);
    } else {
      spdlog::info("real-time: {}", o->message);
    }
  }
  methods_.set_operator_group(config_.api.operator_group);
  methods_.set_limits({config_.api.max_answer_bytes, config_.api.max_batch});
  api_ = std::make_unique<ApiServer>(io_, config_.api, methods_);
  if (auto s = api_->listen(); !s) {
    return s;
  }
  for (const auto& handler : start_handlers_) {
    if (auto s = handler(); !s) {
      api_->stop();
      return s;
    }
  }
  wait_for_signal();
  notifier_.ready(status_line());
  notifier_.start_watchdog();
  spdlog::info("palpad ready: {}", status_line());
  return {};
}

void App::wait_for_signal() {
  signals_.async_wait([this](error_code ec, int signo) {
    if (ec) {
      return;
    }
    if (signo == SIGHUP) {
      reload();
      wait_for_signal();
      return;
    }
    request_stop(signo == SIGTERM ? "SIGTERM" : "SIGINT");
  });
}

void App::reload() {
  if (config_.source.empty()) {
    spdlog::warn("SIGHUP: no configuration file to re-read");
    return;
  }
  if (reloading_) {
    spdlog::warn("SIGHUP: a re-read is already in progress; this one is ignored");
    return;
  }
  reloading_ = true;
  notifier_.reloading();
  // Reading the file and loading the model (milliseconds to seconds) happen on the reload worker,
  // not on the io thread that runs the FRI cycle (issue 16); the result is applied back here.
  reload_worker_.post([this, source = config_.source] {
    std::optional<Config> next;
    std::string error;
    try {
      next = load_config(source);
      // A model that does not load is refused as at start (the running one stays until a
      // restart).
      if (auto model = load_recognition_model(next->recognition); !model) {
        throw ConfigError(model.error().message);
      }
    } catch (const ConfigError& e) {
      next.reset();
      error = e.what();
    }
    inbox_.post([this, next = std::move(next), error = std::move(error)]() mutable {
      reloading_ = false;
      if (stopping_) {
        return;
      }
      if (!next) {
        spdlog::error("SIGHUP: {}: {}; keeping the running configuration", config_.source.string(),
                      error);
        notifier_.ready(status_line());
        return;
      }
      apply_reload(std::move(*next));
    });
  });
}

void App::apply_reload(Config next) {
  if (options_.socket) {
    next.api.socket = *options_.socket;
  }
  if (next.logging.level != config_.logging.level) {
    spdlog::info("SIGHUP: logging.level {} -> {}", to_string(config_.logging.level),
                 to_string(next.logging.level));
    set_log_level(next.logging.level);
  }
  // Only the log level changes in place; everything else belongs to a socket or a device session
  // that stays as it is until a restart, unless its component adopts it in a reload handler.
  std::string later;
  auto note = [&later](bool changed, const char* name) {
    if (changed) {
      later += (later.empty() ? "" : ", ") + std::string(name);
    }
  };
  note(next.api != config_.api, "api");
  note(next.realtime != config_.realtime, "realtime");
  note(next.fri != config_.fri, "fri");
  note(next.gripper != config_.gripper, "gripper");
  note(next.fingers != config_.fingers, "fingers");
  note(next.limits != config_.limits, "limits");
  note(next.tool != config_.tool, "tool");
  note(next.explorer != config_.explorer, "explorer");
  note(next.store != config_.store, "store");
  note(next.recognition != config_.recognition, "recognition");
  const Config before = config_;
  config_.logging = next.logging;
  for (const auto& handler : reload_handlers_) {
    handler(before, next);
  }
  if (!later.empty()) {
    spdlog::warn("SIGHUP: changes in {} take effect after a restart", later);
  }
  spdlog::info("SIGHUP: configuration re-read");
  notifier_.ready(status_line());
}

void App::request_stop(std::string_view reason) {
  if (stopping_) {
    return;
  }
  stopping_ = true;
  spdlog::info("{}: stopping", reason);
  notifier_.stopping("stopping (" + std::string(reason) + ")");
  notifier_.stop_watchdog();
  for (auto it = stop_handlers_.rbegin(); it != stop_handlers_.rend(); ++it) {
    (*it)();
  }
  if (api_) {
    api_->stop();
  }
  error_code ec;
  signals_.cancel(ec);
}

int App::run() {
  while (!stopping_) {
    if (io_.run_one() == 0) {
      break;
    }
  }
  inbox_.close();  // what the worker answered before it went idle still runs, below
  // The handlers of the operations cancelled above still run, within a bound.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (io_.run_one_until(deadline) != 0) {
  }
  if (!io_.stopped()) {
    spdlog::warn("shutdown: operations still pending after 2 s; leaving them");
  }
  spdlog::info("palpad stopped");
  flush_log();
  return 0;
}

}  // namespace palpa::daemon
