#include "daemon/explorer/explorer.hpp"

#include <algorithm>

#include "estimation/estimate_trace.hpp"

namespace palpa::daemon::explorer {

const char* to_string(GripperCommandKind kind) {
  switch (kind) {
    case GripperCommandKind::kMove:
      return "move";
    case GripperCommandKind::kGrasp:
      return "grasp";
    case GripperCommandKind::kRelease:
      return "release";
    case GripperCommandKind::kStop:
      return "stop";
    case GripperCommandKind::kSetForceLimit:
      return "set_force_limit";
  }
  return "unknown";
}

const char* to_string(RunStatus status) {
  return status == RunStatus::kCompleted ? "completed" : "aborted";
}

struct Explorer::State {
  bool running = false;
  std::vector<Phase> phases;
};

Explorer::Explorer(const ExplorerOptions& options, GripperPort& gripper, RunSink& sink)
    : options_(options), gripper_(gripper), sink_(sink), state_(std::make_unique<State>()) {}

Explorer::~Explorer() = default;

Status Explorer::start(const ExploreRequest& request) {
  if (state_->running) {
    return fail("a run is going on");
  }
  state_->phases = request.phases.empty() ? options_.phases : request.phases;
  state_->running = true;
  return {};
}

void Explorer::abort(std::string_view /*reason*/) { state_->running = false; }

CycleOutput Explorer::cycle(const CycleInput& /*input*/) noexcept { return {}; }

void Explorer::on_gripper_done(std::uint32_t /*id*/, bool /*ok*/, std::string_view /*message*/) {}

bool Explorer::running() const { return state_->running; }

Progress Explorer::progress() const {
  Progress p;
  p.running = state_->running;
  p.estimate = estimate_;
  return p;
}

estimation::Trace Explorer::completed_trace() const { return trace_; }

estimation::Estimate Explorer::estimate(const estimation::Trace& trace, const ExplorerOptions& options,
                                        const std::string& name) {
  return estimation::estimate_trace(trace, name, options.estimation);
}

void Explorer::set_estimate(estimation::Estimate estimate) { estimate_ = std::move(estimate); }

estimation::Estimate Explorer::estimate_now() {
  estimation::Estimate e = estimate(completed_trace(), options_);
  set_estimate(e);
  return e;
}

}  // namespace palpa::daemon::explorer
