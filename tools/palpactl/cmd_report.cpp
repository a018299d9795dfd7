// palpactl report (ID | --trace FILE) [-o OUT] [--truth FILE]: one run (palpad's `run` and
// `export`) or one trace file as a self-contained HTML report with plots (run_report.hpp).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "estimation/trace.hpp"
#include "tools/palpactl/command.hpp"
#include "tools/palpactl/daemon_call.hpp"
#include "tools/palpactl/run_report.hpp"

namespace palpactl {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The store's answers come from palpad's worker, behind whatever it is doing for a run.
constexpr std::chrono::seconds kStoreTimeout{60};
constexpr const char* kWho = "palpactl report: ";

struct ReportOptions {
  std::optional<std::int64_t> id;
  std::string trace;
  std::string truth;
  std::string output;  // "-": stdout
  std::string method = "palpa";
  double com_bound_mm = 5.0;
};

std::optional<palpa::estimation::Trace> parse_trace(std::istream& in, const std::string& what) {
  auto trace = palpa::estimation::read_trace(in);
  if (!trace) {
    std::cerr << kWho << what << ": " << trace.error().message << "\n";
    return std::nullopt;
  }
  return std::move(*trace);
}

// The truth beside a trace file (NAME.jsonl → NAME.truth.json) or the one --truth names. A named
// file that cannot be read is an error; one found beside the trace that cannot is only said.
bool load_truth(const ReportOptions& o, json& truth) {
  fs::path path = o.truth;
  const bool named = !o.truth.empty();
  if (!named) {
    if (o.trace.empty()) {
      return true;
    }
    path = o.trace;
    path.replace_extension(".truth.json");
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      return true;
    }
  }
  std::ifstream in(path);
  json parsed = in ? json::parse(in, nullptr, false) : json(json::value_t::discarded);
  if (!in.is_open() || parsed.is_discarded() || !parsed.is_object()) {
    std::cerr << kWho << path.string() << ": "
              << (!in.is_open() ? "cannot open"
                                : "not a JSON object (trace-v1.md \"Ground truth\")")
              << (named ? "\n" : "; the report goes without truth\n");
    return !named;
  }
  truth = std::move(parsed);
  return true;
}

int write_report(const std::string& output, const std::string& page, const GlobalOptions& global) {
  if (output == "-") {
    std::cout << page << std::flush;
    return std::cout ? kOk : kFailed;
  }
  std::ofstream out(output, std::ios::binary | std::ios::trunc);
  out << page;
  out.close();
  if (!out) {
    std::cerr << kWho << output << ": cannot write\n";
    return kFailed;
  }
  if (global.json) {
    std::cout << json{{"report", output}, {"bytes", page.size()}}.dump() << "\n";
  } else {
    std::cout << "wrote " << output << " (" << page.size() << " bytes)\n";
  }
  return kOk;
}

int run_report(const ReportOptions& o, const GlobalOptions& global) {
  ReportInput input;
  json run;
  json truth;
  input.options.method =
      o.method == "thesis" ? palpa::estimation::Method::kThesis : palpa::estimation::Method::kPalpa;
  input.options.mass_com.com_std_bound = o.com_bound_mm * 1e-3;
  if (!load_truth(o, truth)) {
    return kFailed;
  }
  if (truth.is_object()) {
    input.truth = &truth;
  }
  std::optional<palpa::estimation::Trace> trace;
  std::string output = o.output;
  if (o.id) {
    const std::string id = std::to_string(*o.id);
    input.name = "run " + id;
    const DaemonCall run_call{.method = "run",
                              .params = json{{"id", *o.id}},
                              .timeout = kStoreTimeout,
                              .what = "run " + id};
    int rc = call_palpad(global, run_call, [&run](const json& result) {
      run = result.is_object() ? result : json::object();
      return kOk;
    });
    if (rc != kOk) {
      return rc;
    }
    std::string text;
    const DaemonCall export_call{.method = "export",
                                 .params = json{{"id", *o.id}},
                                 .timeout = kStoreTimeout,
                                 .what = "export " + id};
    rc = call_palpad(global, export_call, [&text, &id](const json& result) {
      const auto it = result.is_object() ? result.find("trace") : result.end();
      if (!result.is_object() || it == result.end() || !it->is_string()) {
        std::cerr << kWho << "export " << id << ": palpad's answer has no trace\n";
        return static_cast<int>(kFailed);
      }
      text = it->get<std::string>();
      return static_cast<int>(kOk);
    });
    if (rc != kOk) {
      return rc;
    }
    input.run = &run;
    std::istringstream in(text);
    trace = parse_trace(in, "run " + id + "'s exported trace");
    if (output.empty()) {
      output = "run-" + id + ".html";
    }
  } else {
    input.name = o.trace;
    std::ifstream in(o.trace);
    if (!in) {
      std::cerr << kWho << o.trace << ": cannot open\n";
      return kFailed;
    }
    trace = parse_trace(in, o.trace);
    if (output.empty()) {
      output = fs::path(o.trace).stem().string() + ".html";
    }
  }
  if (!trace) {
    return kFailed;
  }
  input.trace = &*trace;
  return write_report(output, build_report(input), global);
}

std::function<int()> setup(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<ReportOptions>();
  app.description(
      "one run (from palpad) or one trace file as a self-contained HTML report with plots");
  auto* id = app.add_option_function<std::int64_t>(
      "id", [o](std::int64_t v) { o->id = v; }, "the run's id (palpactl runs)");
  auto* trace =
      app.add_option("--trace", o->trace, "offline: a palpa-trace v1 file instead of a run")
          ->check(CLI::ExistingFile);
  id->excludes(trace);
  trace->excludes(id);
  app.add_option("-o,--output", o->output,
                 "the HTML file to write (default run-ID.html, or the trace's name with .html; "
                 "- for stdout)");
  app.add_option("--truth", o->truth,
                 "a truth file to show beside the estimates (default: NAME.truth.json beside "
                 "--trace FILE, when there is one)")
      ->check(CLI::ExistingFile);
  app.add_option("--method", o->method, "the plots' estimation: palpa (default) or thesis")
      ->check(CLI::IsMember({"palpa", "thesis"}));
  app.add_option("--com-bound-mm", o->com_bound_mm,
                 "a COM component with a larger std [mm] is reported as not observable")
      ->check(CLI::PositiveNumber);
  return [o, &global]() -> int {
    if (!o->id && o->trace.empty()) {
      std::cerr << kWho << "give a run ID or --trace FILE\n";
      return kUsage;
    }
    return run_report(*o, global);
  };
}

}  // namespace
}  // namespace palpactl

PALPACTL_COMMAND("report", palpactl::setup);
