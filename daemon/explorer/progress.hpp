// How far a run has come (Progress::fraction, 0..1 over the whole run: each phase an equal share,
// each stage a fixed part of it) and when the sink hears of it: on a new stage or step, or when
// the fraction moved by a hundredth. Allocation-free: on the FRI cycle.
#pragma once

#include "daemon/explorer/explorer.hpp"
#include "daemon/explorer/run_state.hpp"

namespace palpa::daemon::explorer::detail {

double run_fraction(const RunState& s) noexcept;
// Progress::steps for the phase and stage the run is in.
int phase_steps(const RunState& s) noexcept;

// Updates s.progress from the state and tells the sink when it changed enough.
void notify_progress(RunState& s, RunSink& sink) noexcept;

}  // namespace palpa::daemon::explorer::detail
