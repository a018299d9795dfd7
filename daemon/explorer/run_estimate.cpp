// estimate_run (run_estimate.hpp).
#include "daemon/explorer/run_estimate.hpp"

#include "estimation/estimate_trace.hpp"

namespace palpa::daemon::explorer {

estimation::Estimate estimate_run(const estimation::Trace& trace, const ExplorerOptions& options,
                                  const std::vector<std::string>& plan_warnings,
                                  const std::string& name) {
  return estimate_run_detailed(trace, options, plan_warnings, name).estimate;
}

estimation::TraceEstimation estimate_run_detailed(const estimation::Trace& trace,
                                                  const ExplorerOptions& options,
                                                  const std::vector<std::string>& plan_warnings,
                                                  const std::string& name) {
  estimation::EstimationOptions e = options.estimation;
  e.contact_threshold = options.contact_threshold;
  estimation::TraceEstimation out = estimation::estimate_trace_detailed(trace, name, e);
  for (const auto& w : plan_warnings) {
    out.estimate.warnings.push_back("pose planner: " + w);
  }
  return out;
}

}  // namespace palpa::daemon::explorer
