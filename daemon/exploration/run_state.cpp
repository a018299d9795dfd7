// The run state's transition table and its logging (run_state.hpp).
#include "daemon/exploration/run_state.hpp"

#include <spdlog/spdlog.h>

namespace palpa::daemon {

namespace {

struct Transition {
  RunPhase from;
  RunEvent event;
  RunPhase to;
};

// Every legal transition; anything else is refused.
constexpr std::array<Transition, 14> kTransitions{{
    {RunPhase::kIdle, RunEvent::kCellNotReady, RunPhase::kWaitingForCell},
    {RunPhase::kWaitingForCell, RunEvent::kCellReady, RunPhase::kIdle},
    {RunPhase::kWaitingForCell, RunEvent::kCancel, RunPhase::kIdle},
    {RunPhase::kIdle, RunEvent::kBiasStarted, RunPhase::kBiasing},
    {RunPhase::kBiasing, RunEvent::kCancel, RunPhase::kIdle},
    {RunPhase::kBiasing, RunEvent::kExplorerStarted, RunPhase::kCreating},
    {RunPhase::kCreating, RunEvent::kRunCreated, RunPhase::kRunning},
    {RunPhase::kCreating, RunEvent::kCreationFailed, RunPhase::kStopping},
    {RunPhase::kRunning, RunEvent::kRunEnding, RunPhase::kEnding},
    {RunPhase::kEnding, RunEvent::kEndWritten, RunPhase::kStopping},
    {RunPhase::kStopping, RunEvent::kExplorerStopped, RunPhase::kIdle},
    // The explorer stopping while its run is being created or is in the store changes nothing
    // (not logged): the run's end follows from the explorer's outcome (kRunEnding, or the
    // creation's answer), and settle() looks again after kEndWritten and kCreationFailed.
    {RunPhase::kCreating, RunEvent::kExplorerStopped, RunPhase::kCreating},
    {RunPhase::kRunning, RunEvent::kExplorerStopped, RunPhase::kRunning},
    {RunPhase::kEnding, RunEvent::kExplorerStopped, RunPhase::kEnding},
}};

}  // namespace

const char* to_string(RunPhase phase) noexcept {
  switch (phase) {
    case RunPhase::kIdle:
      return "idle";
    case RunPhase::kWaitingForCell:
      return "waiting for the cell";
    case RunPhase::kBiasing:
      return "biasing";
    case RunPhase::kCreating:
      return "creating";
    case RunPhase::kRunning:
      return "running";
    case RunPhase::kEnding:
      return "ending";
    case RunPhase::kStopping:
      return "stopping";
  }
  return "?";
}

const char* to_string(RunEvent event) noexcept {
  switch (event) {
    case RunEvent::kCellNotReady:
      return "cell not ready";
    case RunEvent::kCellReady:
      return "cell ready";
    case RunEvent::kBiasStarted:
      return "bias started";
    case RunEvent::kCancel:
      return "cancel";
    case RunEvent::kExplorerStarted:
      return "explorer started";
    case RunEvent::kRunCreated:
      return "run created";
    case RunEvent::kCreationFailed:
      return "creation failed";
    case RunEvent::kRunEnding:
      return "run ending";
    case RunEvent::kEndWritten:
      return "end written";
    case RunEvent::kExplorerStopped:
      return "explorer stopped";
  }
  return "?";
}

std::optional<RunPhase> next_phase(RunPhase from, RunEvent event) noexcept {
  for (const Transition& t : kTransitions) {
    if (t.from == from && t.event == event) {
      return t.to;
    }
  }
  return std::nullopt;
}

bool RunState::transition(RunEvent event) noexcept {
  const std::optional<RunPhase> to = next_phase(phase_, event);
  if (!to) {
    ++refused_;
    return false;
  }
  phase_ = *to;
  if (event == RunEvent::kEndWritten) {
    run_id_.reset();
  }
  return true;
}

bool RunState::apply(RunEvent event, std::string_view why) {
  const RunPhase from = phase_;
  if (!transition(event)) {
    spdlog::error("run state: {} refused in {}{}{}", to_string(event), to_string(from),
                  why.empty() ? "" : ": ", why);
    return false;
  }
  if (from != phase_) {
    spdlog::info("run state: {} -> {} ({}{}{})", to_string(from), to_string(phase_),
                 to_string(event), why.empty() ? "" : ": ", why);
  }
  return true;
}

bool RunState::run_created(std::int64_t id) {
  if (!apply(RunEvent::kRunCreated, "run " + std::to_string(id))) {
    return false;
  }
  run_id_ = id;
  return true;
}

void RunState::settle(bool explorer_running) {
  if (phase_ == RunPhase::kStopping && !explorer_running) {
    apply(RunEvent::kExplorerStopped);
  }
}

bool RunState::apply_on_cycle(RunEvent event) noexcept {
  const RunPhase from = phase_;
  const bool legal = transition(event);
  if (legal && from == phase_) {
    return true;  // nothing to log
  }
  if (noted_count_ < noted_.size()) {
    noted_[noted_count_++] = Noted{from, event, legal};
  } else {
    ++noted_lost_;
  }
  return legal;
}

void RunState::log_noted() {
  for (std::size_t i = 0; i < noted_count_; ++i) {
    const Noted& n = noted_[i];
    if (n.legal) {
      spdlog::info("run state: {} -> {} ({}, on the cycle)", to_string(n.from),
                   to_string(next_phase(n.from, n.event).value_or(n.from)), to_string(n.event));
    } else {
      spdlog::error("run state: {} refused in {} (on the cycle)", to_string(n.event),
                    to_string(n.from));
    }
  }
  if (noted_lost_ > 0) {
    spdlog::warn(
        "run state: {} transitions on the cycle not logged (more than {} between two wakes)",
        noted_lost_, noted_.size());
  }
  noted_count_ = 0;
  noted_lost_ = 0;
}

}  // namespace palpa::daemon
