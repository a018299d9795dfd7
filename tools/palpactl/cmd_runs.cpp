// palpactl runs / run ID / export ID: the stored explorations, one result, one run as a trace.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "tools/palpactl/command.hpp"
#include "tools/palpactl/daemon_call.hpp"
#include "tools/palpactl/run_text.hpp"

namespace palpactl {
namespace {

using nlohmann::json;

// The store's answers come from palpad's worker, behind whatever it is doing for a run.
constexpr std::chrono::seconds kStoreTimeout{60};

std::string text(const json& v) {
  if (v.is_string()) {
    return v.get<std::string>();
  }
  return v.is_null() ? "-" : v.dump();
}

// `runs`: one line per run, or with --json one object per run.
int print_runs(const json& result, bool as_json) {
  const json runs = result.value("runs", json::array());
  if (as_json) {
    for (const auto& r : runs) {
      std::cout << r.dump() << "\n";
    }
    return kOk;
  }
  if (runs.empty()) {
    std::cout << "no runs stored\n";
    return kOk;
  }
  std::printf("%6s  %-24s  %-11s  %-16s  %8s  %s\n", "id", "started", "status", "label", "samples",
              "reason");
  for (const auto& r : runs) {
    std::printf("%6s  %-24s  %-11s  %-16s  %8s  %s\n", text(r.value("run_id", json())).c_str(),
                text(r.value("started", json())).c_str(), text(r.value("status", json())).c_str(),
                text(r.value("label", json())).c_str(), text(r.value("samples", json())).c_str(),
                r.contains("reason") && r["reason"].is_string()
                    ? r["reason"].get<std::string>().c_str()
                    : "");
  }
  return kOk;
}

// `export`: the trace is already JSON Lines; --json changes nothing here.
int print_trace(const json& result) {
  if (!result.contains("trace") || !result["trace"].is_string()) {
    std::cerr << "palpactl: export: the daemon's answer has no trace\n";
    return kFailed;
  }
  std::cout << result["trace"].get<std::string>() << std::flush;
  return kOk;
}

std::function<int()> setup_runs(CLI::App& app, const GlobalOptions& global) {
  app.description("the stored explorations, newest last");
  return [&global]() -> int {
    return call_palpad(global, {.method = "runs", .timeout = kStoreTimeout},
                       [&global](const json& result) { return print_runs(result, global.json); });
  };
}

std::function<int()> setup_run(CLI::App& app, const GlobalOptions& global) {
  auto id = std::make_shared<std::int64_t>(0);
  app.description("one stored exploration's result");
  app.add_option("id", *id, "the run's id (palpactl runs)")->required();
  return [id, &global]() -> int {
    const DaemonCall call{.method = "run",
                          .params = json{{"id", *id}},
                          .timeout = kStoreTimeout,
                          .what = "run " + std::to_string(*id)};
    return call_palpad(global, call, json_or(global, [](std::ostream& out, const json& result) {
                         print_run_result(out, result);
                       }));
  };
}

std::function<int()> setup_export(CLI::App& app, const GlobalOptions& global) {
  auto id = std::make_shared<std::int64_t>(0);
  app.description("one stored exploration as a palpa-trace v1 file on stdout");
  app.add_option("id", *id, "the run's id (palpactl runs)")->required();
  return [id, &global]() -> int {
    const DaemonCall call{.method = "export",
                          .params = json{{"id", *id}},
                          .timeout = kStoreTimeout,
                          .what = "export " + std::to_string(*id)};
    return call_palpad(global, call, print_trace);
  };
}

}  // namespace
}  // namespace palpactl

PALPACTL_COMMAND("runs", palpactl::setup_runs);
PALPACTL_COMMAND("run", palpactl::setup_run);
PALPACTL_COMMAND("export", palpactl::setup_export);
