// Features of one exploration's estimate (estimation/estimate.hpp): what the daemon, palpactl and
// the tests hand to the recogniser.
#pragma once

#include <optional>
#include <string>

#include "estimation/estimate.hpp"
#include "estimation/estimate_trace.hpp"
#include "estimation/recognition/features.hpp"
#include "estimation/trace.hpp"

namespace palpa::recognition {

// Mass, stiffness (linear k; a power law's effective_stiffness(); rigid → `rigid`), μ_s and μ_k
// with their spreads. A quantity the estimate does not have stays empty (scale() then says which);
// a value without a spread gets spread 0 (the class spread still bounds the distance).
Features features_from(const estimation::Estimate& estimate);

// One trace through the estimators (estimate_trace with `options`) and into features; the label
// is the trace header's.
struct TraceFeatures {
  std::optional<std::string> label;
  estimation::Estimate estimate;
  Features features;
};
TraceFeatures features_of_trace(const estimation::Trace& trace, const std::string& name,
                                const estimation::EstimationOptions& options = {});

}  // namespace palpa::recognition
