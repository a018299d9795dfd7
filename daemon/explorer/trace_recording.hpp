// The run's trace as the explorer records it (trace-v1, estimation/trace.hpp): its header and
// storage set up in start(), samples and events appended on the cycle within that storage (no
// allocation) and handed to the sink, and the part of it that may be estimated (the phases that
// ended normally: Explorer::CompletedTraceView).
#pragma once

#include <Eigen/Core>

#include <cstddef>

#include "daemon/explorer/explorer.hpp"
#include "daemon/explorer/plan.hpp"

namespace palpa::daemon::explorer {

// Samples a run may have: max_run_time at sample_period, and a margin (0 for options start()
// refuses).
std::size_t sample_capacity(const ExplorerOptions& options);

// A fresh trace for a run of `plan`: header from the options and the request, samples and events
// cleared, the events' storage reserved for the plan (the samples' was reserved for max_run_time
// once, by the constructor, and clear() keeps it).
void begin_trace(estimation::Trace& trace, const ExplorerOptions& options,
                 const ExploreRequest& request, const RunPlan& plan);

// Appends the event while its reserved storage lasts and tells the sink (which hears every event).
void record_event(estimation::Trace& trace, RunSink& sink, estimation::Event&& event) noexcept;

// One sample of this cycle's readings; false (nothing recorded) when the storage is full.
// `velocity_grasp` is the fingers' velocity in the grasp frame, recorded in slide samples.
bool record_sample(estimation::Trace& trace, RunSink& sink, const CycleInput& in, double now,
                   estimation::Phase phase, int step,
                   const Eigen::Vector3d& velocity_grasp) noexcept;

}  // namespace palpa::daemon::explorer
