// palpactl estimate TRACE... [--method palpa|thesis] [--json]: the estimators on traces, offline.
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "estimation/estimate_json.hpp"
#include "estimation/estimate_trace.hpp"
#include "estimation/stiffness.hpp"
#include "estimation/trace.hpp"
#include "tools/palpactl/command.hpp"
#include "tools/palpactl/estimate_text.hpp"

namespace {

using namespace palpa::estimation;

struct EstimateOptions {
  std::vector<std::string> traces;
  std::string method = "palpa";
  double com_bound_mm = 5.0;
};

std::function<int()> setup(CLI::App& app, const palpactl::GlobalOptions& global) {
  auto opts = std::make_shared<EstimateOptions>();
  app.description("offline: run the estimators on palpa-trace v1 files, one result per trace");
  app.add_option("traces", opts->traces, "palpa-trace v1 files")->required();
  app.add_option("--method", opts->method,
                 "palpa (default) or thesis (the baseline; its mass and COM only on the "
                 "thesis's 0-10 deg poses, else with a warning)")
      ->check(CLI::IsMember({"palpa", "thesis"}));
  app.add_option("--com-bound-mm", opts->com_bound_mm,
                 "a COM component with a larger std [mm] is reported as not observable")
      ->check(CLI::PositiveNumber);
  return [opts, &global]() {
    EstimationOptions options;
    options.method = opts->method == "thesis" ? Method::kThesis : Method::kPalpa;
    options.mass_com.com_std_bound = opts->com_bound_mm * 1e-3;
    int rc = palpactl::kOk;
    for (const auto& path : opts->traces) {
      std::ifstream in(path);
      if (!in) {
        std::cerr << "palpactl estimate: " << path << ": cannot open\n";
        rc = palpactl::kFailed;
        continue;
      }
      auto trace = read_trace(in);
      if (!trace) {
        std::cerr << "palpactl estimate: " << path << ": " << trace.error().message << '\n';
        rc = palpactl::kFailed;
        continue;
      }
      const Estimate e = estimate_trace(*trace, path, options);
      if (global.json) {
        std::cout << to_json(e).dump() << '\n';
      } else {
        palpactl::print_estimate(std::cout, e);
      }
    }
    return rc;
  };
}

}  // namespace

PALPACTL_COMMAND("estimate", setup);
