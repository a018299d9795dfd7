// The cycle bridge (cycle_bridge.hpp): the explorer's input on each FRI cycle, the mailbox to the
// io thread, the gripper commands and their completions.
#include "daemon/exploration/cycle_bridge.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace palpa::daemon {

CycleBridge::CycleBridge(asio::io_context& io, const Config& config, RunState& state,
                         Listener& listener)
    : io_(io),
      config_(config),
      state_(state),
      listener_(listener),
      cell_check_cycles_(static_cast<std::uint64_t>(
          std::max<std::int64_t>(1, kCellCheck.count() / std::max(1, config.fri.send_period_ms)))) {
  mailbox_.finished_reason.reserve(256);
}

void CycleBridge::attach(Cell& cell, explorer::Explorer& explorer) {
  cell_ = &cell;
  explorer_ = &explorer;
}

void CycleBridge::attach_store(store::Store& store) {
  store_ = &store;
}

// ---- the cycle
// -----------------------------------------------------------------------------------

std::optional<fri::JointArray> CycleBridge::on_cycle(const fri::RobotState& state) noexcept {
  ++cycles_;
  // Gripper completions at the cycle the capture fixes (gripper_completions.hpp), before the
  // explorer's cycle looks at them.
  gripper_completions_.cycle_started(cycles_, cell_->gripper_reads());
  gripper_completions_.take_due(cycles_, [this](const GripperCompletions::Completion& c) {
    hand_over_gripper_done(c.id, c.ok, c.text());
  });
  session_state_ = state.session_state;
  if (state_.is(RunPhase::kWaitingForCell) && cycles_ % cell_check_cycles_ == 0) {
    mailbox_.cell_check_due = true;
    wake();
  }
  const double dt = state.sample_time > 0.0
                        ? state.sample_time
                        : 1e-3 * static_cast<double>(config_.fri.send_period_ms);
  clock_ += dt;
  // Every cycle, running or not: the explorer plans a run from the latest measured joints.
  explorer::CycleInput in;
  in.t = clock_;
  in.dt = dt;
  const auto& measured = state.message.measured_joint_position;
  const bool measured_finite = measured && std::all_of(measured->begin(), measured->end(),
                                                       [](double q) { return std::isfinite(q); });
  if (measured_finite) {
    for (std::size_t j = 0; j < measured->size(); ++j) {
      last_finite_q_[static_cast<Eigen::Index>(j)] = (*measured)[j];
    }
  }
  in.q = last_finite_q_;
  in.guard_stopped = state.guard_stop != fri::GuardStop::kNone;
  if (in.guard_stopped && !guard_stopped_) {
    mailbox_.guard_stop_pending = true;
    wake();
  }
  guard_stopped_ = in.guard_stopped;
  in.rotation_base_grasp = state.grasp_rotation.value_or(Eigen::Matrix3d::Identity());
  // A quality dip below the minimum is tolerated for fri.timeout_ms (the controller itself ends
  // commanding at POOR); longer, and the explorer stops as for a lost stream.
  if (state.quality >= config_.fri.min_quality) {
    quality_low_since_.reset();
  } else if (!quality_low_since_) {
    quality_low_since_ = clock_;
  }
  const bool quality_ok =
      !quality_low_since_ || clock_ - *quality_low_since_ <= 1e-3 * config_.fri.timeout_ms;
  in.commanding =
      state.session_state == fri::SessionState::kCommandingActive && measured_finite && quality_ok;
  for (std::size_t i = 0; i < 2; ++i) {
    const tactile::FingerReading& r = cell_->finger(i).latest();
    if (r.sample.seq != finger_seq_[i]) {  // a new sample: its age counts from this cycle
      finger_seq_[i] = r.sample.seq;
      finger_seen_[i] = clock_;
    }
    in.fingers[i].wrench = r.sample.wrench;
    in.fingers[i].ok = r.valid;
    in.fingers[i].age = clock_ - finger_seen_[i];
  }
  const wsg50::GripperState& g = cell_->gripper().state();
  in.gripper.width = g.width.value;
  in.gripper.force = g.force.value;
  in.gripper.speed = g.speed.value;
  in.gripper.connected =
      g.connection == wsg50::ConnectionState::kConnected && cell_->gripper_ready();
  in.gripper.fault = g.fast_stop || g.connection == wsg50::ConnectionState::kFaulted;
  in.gripper.busy = gripper_busy_ > 0;
  const bool finished_before = mailbox_.finished_pending;
  const explorer::CycleOutput out = explorer_->cycle(in);
  if (mailbox_.finished_pending && !finished_before) {
    // The run's capture ends with this cycle's answer, not when the posted handler runs: what the
    // io_context runs in between (a fingertip's next exchange) would be in the capture or not
    // depending on the turn, and a replay, which stops comparing there too, would not find it.
    cell_->end_recording_after_answer();
  }
  if (!out.joint_target) {
    return std::nullopt;
  }
  fri::JointArray target{};
  for (std::size_t j = 0; j < target.size(); ++j) {
    target[j] = (*out.joint_target)[static_cast<Eigen::Index>(j)];
  }
  return target;
}

void CycleBridge::wake() noexcept {
  if (wake_posted_) {
    return;
  }
  wake_posted_ = true;
  asio::post(io_, WakeHandler{this});
}

void CycleBridge::command(const explorer::GripperCommand& command) noexcept {
  if (mailbox_.gripper_queued < mailbox_.gripper_queue.size()) {
    mailbox_.gripper_queue[mailbox_.gripper_queued++] = command;
    // Busy from the commanding cycle on, not from when the posted handler sends it: the next
    // cycles' input then does not depend on the handler's turn, and a replay reproduces it.
    ++gripper_busy_;
  } else {
    ++gripper_dropped_;
  }
  wake();
}

void CycleBridge::sample(const estimation::Sample& sample) noexcept {
  const std::optional<std::int64_t> run_id = state_.run_id();
  if (run_id && !store_->append_sample(*run_id, sample)) {
    ++store_dropped_;
  }
}

void CycleBridge::event(const estimation::Event& event) noexcept {
  const std::optional<std::int64_t> run_id = state_.run_id();
  if (run_id && !store_->append_event(*run_id, event)) {
    ++store_dropped_;
  }
  if (event.phase && mailbox_.phase_noted < mailbox_.phase_notes.size() &&
      (event.kind == estimation::EventKind::kPhaseStart ||
       event.kind == estimation::EventKind::kPhaseEnd ||
       event.kind == estimation::EventKind::kAbort)) {
    PhaseNote& note = mailbox_.phase_notes[mailbox_.phase_noted++];
    note.kind = event.kind;
    note.phase = *event.phase;
    note.reason.fill('\0');
    if (event.reason) {
      std::memcpy(note.reason.data(), event.reason->data(),
                  std::min(event.reason->size(), note.reason.size() - 1));
    }
    wake();
  }
}

void CycleBridge::progress(const explorer::Progress&) noexcept {
  mailbox_.progress_dirty = true;
  wake();
}

void CycleBridge::phase_ended(estimation::Phase) noexcept {
  mailbox_.phase_end_pending = true;
  wake();
}

void CycleBridge::finished(const explorer::RunOutcome& outcome) noexcept {
  mailbox_.finished_pending = true;
  mailbox_.finished_status = outcome.status;
  mailbox_.finished_reason.assign(
      outcome.reason.data(), std::min(outcome.reason.size(), mailbox_.finished_reason.capacity()));
  // The explorer stopped: a run already over in the store (kStopping) is over for good; the wake
  // handler logs the transition.
  state_.apply_on_cycle(RunEvent::kExplorerStopped);
  wake();
}

// ---- off the cycle
// -------------------------------------------------------------------------------

void CycleBridge::send_gripper_commands() {
  for (std::size_t i = 0; i < mailbox_.gripper_queued; ++i) {
    run_gripper_command(mailbox_.gripper_queue[i]);
  }
  mailbox_.gripper_queued = 0;
}

void CycleBridge::store_recorded(const estimation::Trace& trace) {
  const std::optional<std::int64_t> run_id = state_.run_id();
  if (!run_id) {
    return;
  }
  std::size_t next_sample = 0;
  for (const estimation::Event& e : trace.events) {
    while (next_sample < e.sample_index && next_sample < trace.samples.size()) {
      sample(trace.samples[next_sample++]);
    }
    if (!store_->append_event(*run_id, e)) {
      ++store_dropped_;
    }
  }
  while (next_sample < trace.samples.size()) {
    sample(trace.samples[next_sample++]);
  }
}

void CycleBridge::note_into(RunNote& note) const {
  note.clock = clock_;
  note.quality_low_since = quality_low_since_;
}

void CycleBridge::resume(const RunNote& note) {
  clock_ = note.clock;
  quality_low_since_ = note.quality_low_since;
}

void CycleBridge::hand_over_gripper_done(std::uint32_t id, bool ok, std::string_view message) {
  --gripper_busy_;
  explorer_->on_gripper_done(id, ok, message);
  if (state_.is(RunPhase::kWaitingForCell) && gripper_busy_ == 0) {
    wake();  // the waiting run starts off the cycle
  }
}

void CycleBridge::run_gripper_command(const explorer::GripperCommand& c) {
  wsg50::Session& g = cell_->gripper();
  auto done = [this, id = c.id](const wsg50::GripperResult<void>& r) {
    const std::string message = r ? std::string() : r.error().describe();
    // Not at once: at the FRI cycle the capture fixes, so that a replay hands it over at the same
    // cycle (gripper_completions.hpp).
    const std::uint64_t late_before = gripper_completions_.late();
    if (!gripper_completions_.add(id, static_cast<bool>(r), message, cell_->gripper_reads())) {
      spdlog::warn("gripper: more than {} command completions pending; one handed over at once",
                   GripperCompletions::kCapacity);
      hand_over_gripper_done(id, static_cast<bool>(r), message);
    } else if (gripper_completions_.late() != late_before) {
      spdlog::warn(
          "gripper: command {} completed more than an FRI cycle after its answer was read; a "
          "replay of this run may hand it over at another cycle",
          id);
    }
  };
  switch (c.kind) {
    case explorer::GripperCommandKind::kMove:
      g.move(c.width, c.speed, done);
      break;
    case explorer::GripperCommandKind::kGrasp:
      g.grasp(c.width, c.speed, c.force > 0.0 ? std::optional<double>(c.force) : std::nullopt,
              done);
      break;
    case explorer::GripperCommandKind::kRelease:
      g.release(c.width, c.speed, done);
      break;
    case explorer::GripperCommandKind::kStop:
      g.stop(done);
      break;
    case explorer::GripperCommandKind::kSetForceLimit:
      g.set_force_limit(c.force, done);
      break;
  }
}

}  // namespace palpa::daemon
