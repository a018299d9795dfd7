// palpactl runs / run ID / export ID: the stored explorations, one result, one run as a trace.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "tools/palpactl/command.hpp"
#include "tools/palpactl/rpc_client.hpp"
#include "tools/palpactl/run_text.hpp"

namespace palpactl {
namespace {

using nlohmann::json;

palpa::Result<json, RpcFailure> call_daemon(const GlobalOptions& global, const std::string& method,
                                            const json& params) {
  auto client = RpcClient::connect(global.socket);
  if (!client) {
    return palpa::fail(client.error());
  }
  return client->call(method, params, std::chrono::seconds(60));
}

int report(const std::string& what, const RpcFailure& failure) {
  std::cerr << "palpactl: " << what << ": " << failure.message << "\n";
  return exit_code_for(failure);
}

std::string text(const json& v) {
  if (v.is_string()) {
    return v.get<std::string>();
  }
  return v.is_null() ? "-" : v.dump();
}

std::function<int()> setup_runs(CLI::App& app, const GlobalOptions& global) {
  app.description("the stored explorations, newest last");
  return [&global]() -> int {
    auto result = call_daemon(global, "runs", nullptr);
    if (!result) {
      return report("runs", result.error());
    }
    const json runs = result->value("runs", json::array());
    if (global.json) {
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
  };
}

std::function<int()> setup_run(CLI::App& app, const GlobalOptions& global) {
  auto id = std::make_shared<std::int64_t>(0);
  app.description("one stored exploration's result");
  app.add_option("id", *id, "the run's id (palpactl runs)")->required();
  return [id, &global]() -> int {
    auto result = call_daemon(global, "run", json{{"id", *id}});
    if (!result) {
      return report("run " + std::to_string(*id), result.error());
    }
    if (global.json) {
      std::cout << result->dump() << "\n";
    } else {
      print_run_result(std::cout, *result);
    }
    return kOk;
  };
}

std::function<int()> setup_export(CLI::App& app, const GlobalOptions& global) {
  auto id = std::make_shared<std::int64_t>(0);
  app.description("one stored exploration as a palpa-trace v1 file on stdout");
  app.add_option("id", *id, "the run's id (palpactl runs)")->required();
  return [id, &global]() -> int {
    auto result = call_daemon(global, "export", json{{"id", *id}});
    if (!result) {
      return report("export " + std::to_string(*id), result.error());
    }
    if (!result->contains("trace") || !(*result)["trace"].is_string()) {
      std::cerr << "palpactl: export: the daemon's answer has no trace\n";
      return kFailed;
    }
    // The trace is already JSON Lines; --json changes nothing here.
    std::cout << (*result)["trace"].get<std::string>() << std::flush;
    return kOk;
  };
}

}  // namespace
}  // namespace palpactl

PALPACTL_COMMAND("runs", palpactl::setup_runs);
PALPACTL_COMMAND("run", palpactl::setup_run);
PALPACTL_COMMAND("export", palpactl::setup_export);
