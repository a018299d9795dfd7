// estimate_run (run_estimate.hpp).
#include "daemon/explorer/run_estimate.hpp"

#include "estimation/estimate_trace.hpp"

namespace palpa::daemon::explorer {

estimation::Estimate estimate_run(const estimation::Trace& trace, const ExplorerOptions& options,
                                  const std::vector<std::string>& plan_warnings,
                                  const std::string& name) {
  estimation::EstimationOptions e = options.estimation;
  e.contact_threshold = options.contact_threshold;
  estimation::Estimate estimate = estimation::estimate_trace(trace, name, e);
  for (const auto& w : plan_warnings) {
    estimate.warnings.push_back("pose planner: " + w);
  }
  return estimate;
}

}  // namespace palpa::daemon::explorer
