// palpactl calibrate pads [--label NAME]: the pad calibration on a rigid object between the fingers
// (palpad's `calibrate_pad`, docs/interfaces.md), with its progress shown as `explore` shows it.
// palpad stores the calibration and uses it for every later run; a calibration on an object that
// is not rigid is refused with the measured figure (the run ends aborted, exit code 1).
#include <iostream>
#include <memory>
#include <string>

#include "tools/palpactl/command.hpp"
#include "tools/palpactl/json_field.hpp"
#include "tools/palpactl/run_call.hpp"
#include "tools/palpactl/run_text.hpp"

namespace palpactl {
namespace {

using nlohmann::json;

struct CalibrateOptions {
  std::string label;
  double timeout_min = 10.0;
  bool json = false;  // --json after `pads` as well
};

void print_calibration(std::ostream& out, const json& result) {
  print_run_result(out, result);
  const json* c = member(result, "pad_calibration");
  if (c != nullptr && c->is_object()) {
    out << "pad calibration " << c->value("id", json()).dump() << " stored ("
        << string_or(*c, "date", "?") << "): palpad uses it for every later run\n";
  } else if (string_or(result, "status") == "finished") {
    out << "no pad calibration was stored (see the warnings)\n";
  }
}

std::function<int()> setup(CLI::App& app, const GlobalOptions& global) {
  app.description("calibrate what palpad calibrates per cell (pads: on a rigid object)");
  app.require_subcommand(1);
  auto opts = std::make_shared<CalibrateOptions>();
  CLI::App* pads = app.add_subcommand(
      "pads", "the pads' model f = k·dⁿ, on a rigid object between the open fingers");
  pads->add_option("--label", opts->label, "the calibration object's name, stored with the run");
  pads->add_option("--timeout-min", opts->timeout_min, "give up waiting for the result after this")
      ->check(CLI::PositiveNumber);
  pads->add_flag("--json", opts->json, "print JSON only, one object per result");
  return [opts, &global]() -> int {
    json params = json::object();
    if (!opts->label.empty()) {
      params["label"] = opts->label;
    }
    GlobalOptions g = global;
    g.json = g.json || opts->json;
    return run_with_progress(
        g, "calibrate_pad", params,
        std::chrono::milliseconds(static_cast<long long>(opts->timeout_min * 60e3)),
        print_calibration);
  };
}

}  // namespace
}  // namespace palpactl

PALPACTL_COMMAND("calibrate", palpactl::setup);
