// The estimation of a run (docs/estimation.md): estimation::estimate_trace over a run's completed
// trace with the explorer's estimation settings, and the run plan's warnings (the pose planner's
// reduced tilts and dropped poses) added, so that every result of a run says how its poses were
// planned. Pure and thread-safe: palpad runs it on its exploration worker.
#pragma once

#include <string>
#include <vector>

#include "daemon/explorer/options.hpp"
#include "estimation/estimate.hpp"
#include "estimation/estimate_trace.hpp"
#include "estimation/trace.hpp"

namespace palpa::daemon::explorer {

// `plan_warnings`: Explorer::plan_warnings() of the run (copied where the explorer lives, not read
// from another thread). Each becomes the warning "pose planner: <warning>", after the estimate's
// own.
estimation::Estimate estimate_run(const estimation::Trace& trace, const ExplorerOptions& options,
                                  const std::vector<std::string>& plan_warnings,
                                  const std::string& name = "run");
// The same, with what the fits were made on (the pad calibration's rigidity check reads its fit).
estimation::TraceEstimation estimate_run_detailed(const estimation::Trace& trace,
                                                  const ExplorerOptions& options,
                                                  const std::vector<std::string>& plan_warnings,
                                                  const std::string& name = "run");

}  // namespace palpa::daemon::explorer
