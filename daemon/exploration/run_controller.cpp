// The run controller (run_controller.hpp): a run from `explore` to its stored result.
#include "daemon/exploration/run_controller.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <utility>

#include "daemon/exploration/gripper_fault_policy.hpp"
#include "daemon/exploration/next_step.hpp"
#include "daemon/exploration/rpc_methods.hpp"
#include "daemon/explorer/safety.hpp"
#include "estimation/estimate_json.hpp"

namespace palpa::daemon {

using nlohmann::json;

namespace {

store::RunStatus store_status(explorer::RunStatus s) {
  return s == explorer::RunStatus::kCompleted ? store::RunStatus::kFinished
                                              : store::RunStatus::kAborted;
}

}  // namespace

RunController::RunController(App& app)
    : app_(app),
      config_(app.config()),
      options_(explorer::options_from_config(app.config())),
      bridge_(app.io(), config_, state_, *this),
      watchdog_(
          app.io(), std::chrono::milliseconds(config_.fri.timeout_ms),
          [this] { return bridge_.cycles(); }, [this] { on_stream_silent(); }),
      bias_timer_(app.io()),
      cell_wait_timer_(app.io()) {
  init(std::nullopt);
}

RunController::RunController(App& app, transport::ReplaySet replay)
    : app_(app),
      config_(app.config()),
      options_(explorer::options_from_config(app.config())),
      bridge_(app.io(), config_, state_, *this),
      watchdog_(
          app.io(), std::chrono::milliseconds(config_.fri.timeout_ms),
          [this] { return bridge_.cycles(); }, [this] { on_stream_silent(); }),
      bias_timer_(app.io()),
      cell_wait_timer_(app.io()) {
  init(std::move(replay));
}

RunController::~RunController() = default;

void RunController::init(std::optional<transport::ReplaySet> replay) {
  finisher_ = std::make_unique<RunFinisher>(app_.inbox(), worker_, config_, options_);
  explorer_ = std::make_unique<explorer::Explorer>(options_, bridge_, bridge_);
  cell_ = replay ? std::make_unique<Cell>(app_.io(), config_, bridge_, std::move(*replay))
                 : std::make_unique<Cell>(app_.io(), config_, bridge_);
  bridge_.attach(*cell_, *explorer_);
  capture_ = std::make_unique<CaptureRotation>(app_.inbox(), config_, *cell_, worker_);
  opening_ = std::make_unique<GripperOpening>(app_.io(), *explorer_, bridge_, *cell_);
  // A run waiting for the fingertips' fresh bias starts on the frame that completes it.
  for (std::size_t i = 0; i < 2; ++i) {
    cell_->finger(i).on_sample([this](const tactile::FingerSample&) { on_finger_sample(); });
  }
  register_exploration_methods(app_, *this);
}

Status RunController::start() {
  std::error_code ec;
  std::filesystem::create_directories(config_.store.database.parent_path(), ec);
  auto store = store::Store::open(config_.store.database);
  if (!store) {
    return fail("store: " + config_.store.database.string() + ": " + store.error().message);
  }
  store_ = std::move(*store);
  bridge_.attach_store(*store_);
  if (auto calibration = store_->latest_pad_calibration(); !calibration) {
    spdlog::warn("store: the pad calibrations cannot be read ({}): runs use explorer.pad_k",
                 calibration.error().message);
  } else if ((pad_calibration_ = *calibration)) {
    spdlog::info("pad calibration {} of {} (run {}) in use", pad_calibration_->id,
                 pad_calibration_->created, pad_calibration_->run_id.value_or(0));
  }
  if (config_.store.capture) {
    std::filesystem::create_directories(config_.store.capture_dir, ec);
    if (ec) {
      return fail("store.capture_dir: " + config_.store.capture_dir.string() + ": " + ec.message());
    }
  }
  if (auto s = cell_->start(); !s) {
    return s;
  }
  watchdog_.start();
  capture_->prepare();
  app_.on_stop([this] { stop("daemon stopping"); });
  return {};
}

void RunController::stop(const std::string& reason) {
  if (state_.is(RunPhase::kWaitingForCell)) {
    cancel_waiting_start("explore: " + reason);
  }
  if (state_.is(RunPhase::kBiasing)) {
    cancel_biasing("explore: " + reason);
  }
  if (explorer_->running() || state_.run_id()) {
    explorer_->abort(reason);
    end_run(explorer::RunStatus::kAborted, reason);
  }
  watchdog_.cancel();
  // Wait for the run's end to be written before the devices and the loop go.
  worker_.post([] {});
  worker_.wait_idle(std::chrono::seconds(10));
  cell_->stop();
  capture_->close_spare();
}

// ---- after the cycle
// -----------------------------------------------------------------------------

void RunController::on_wake() {
  state_.log_noted();
  CycleBridge::Mailbox& m = bridge_.mailbox();
  const bool creating = state_.is(RunPhase::kCreating);
  if (m.finished_pending && !creating) {
    // The run's capture ends with its last cycle: what the run's end sends (the gripper opening)
    // is not part of it, whenever the writes complete; a replay stops comparing at the same point.
    capture_->stop_recording();
  }
  bridge_.send_gripper_commands();
  if (m.guard_stop_pending) {
    m.guard_stop_pending = false;
    publish_guard_state();
  }
  // A run's first phase can start before the store has given the run its id (on_run_begun):
  // its notes wait for the id, so that the log and the subscribers see which run they are of.
  const std::optional<std::int64_t> run_id = state_.run_id();
  for (std::size_t i = 0; !creating && i < m.phase_noted; ++i) {
    const CycleBridge::PhaseNote& note = m.phase_notes[i];
    json params = {{"run_id", run_id ? json(*run_id) : json(nullptr)},
                   {"event", estimation::to_string(note.kind)},
                   {"phase", estimation::to_string(note.phase)}};
    if (note.reason[0] != '\0') {
      params["reason"] = std::string(note.reason.data());
    }
    spdlog::info("run {}: {} {}{}", run_id.value_or(0), estimation::to_string(note.kind),
                 estimation::to_string(note.phase),
                 note.reason[0] != '\0' ? std::string(": ") + note.reason.data() : std::string());
    subscribers_.publish("phase", params);
  }
  if (!creating) {
    m.phase_noted = 0;
  }
  if (m.progress_dirty) {
    m.progress_dirty = false;
    subscribers_.publish("progress", progress());
    app_.refresh_status();
  }
  if (m.phase_end_pending && run_id) {
    m.phase_end_pending = false;
    estimate_in_background(*run_id, false, store::RunStatus::kRunning, std::nullopt);
  }
  if (m.finished_pending && !creating) {
    m.finished_pending = false;
    std::string reason = m.finished_reason;
    if (reason == explorer::kGuardStopReason && cell_->arm().guard().stopped()) {
      // The guard's detail (joint, value, limit), formatted here, off the cycle path.
      reason += ": " + fri::describe(cell_->arm().guard().stop_detail());
    }
    end_run(m.finished_status, reason);
  }
  if (m.cell_check_due) {
    m.cell_check_due = false;
    resume_waiting_start();
  }
}

void RunController::on_stream_silent() {
  if (explorer_->running() && state_.is(RunPhase::kRunning)) {
    // No monitoring message, hence no cycle: the explorer cannot see it, so the run ends here
    // (the controller stops the arm itself when its client goes quiet, protocols.md §3.7).
    const std::string reason = "FRI stream lost: no monitoring message for " +
                               std::to_string(config_.fri.timeout_ms) + " ms";
    explorer_->abort(reason);
    end_run(explorer::RunStatus::kAborted, reason);
  }
}

// ---- admission
// -----------------------------------------------------------------------------------

void RunController::explore(const explorer::ExploreRequest& request, Responder respond,
                            bool wait_for_cell) {
  if (state_.is(RunPhase::kWaitingForCell)) {
    respond(fail(operation_failed("explore: another exploration is waiting for the cell (" +
                                  waiting_for_ + "); palpactl abort stops it")));
    return;
  }
  if (state_.busy()) {
    respond(fail(operation_failed("an exploration is already running (run " +
                                  std::to_string(state_.run_id().value_or(0)) +
                                  "); palpactl abort stops it")));
    return;
  }
  const Readiness r = judge_readiness(cell_facts());
  switch (r.verdict) {
    case Readiness::Verdict::kRefuse:
      respond(fail(operation_failed("explore: " + r.what)));
      return;
    case Readiness::Verdict::kWait:
      if (!wait_for_cell && !r.busy) {
        respond(fail(operation_failed("explore: " + r.refusal)));
        return;
      }
      start_waiting(request, std::move(respond), wait_for_cell, r);
      return;
    case Readiness::Verdict::kReady:
      break;
  }
  begin_biasing(request, std::move(respond));
}

void RunController::open_gripper(std::optional<double> width, Responder respond) {
  if (state_.busy()) {
    respond(
        fail(operation_failed("open_gripper: an exploration is waiting, biasing or running; "
                              "palpactl abort stops it")));
    return;
  }
  opening_->open(width.value_or(options_.open_width), std::move(respond));
}

CellFacts RunController::cell_facts() const {
  CellFacts f;
  f.fri_cycles = bridge_.cycles();
  f.fri_silent = watchdog_.silent();
  f.fri_timeout_ms = config_.fri.timeout_ms;
  f.fri_session = bridge_.session_state();
  const fri::CommandGuard& guard = cell_->arm().guard();
  f.monitor_only = guard.monitor_only();
  if (guard.stopped()) {
    f.guard_stop = fri::describe(guard.stop_detail());
  }
  const json gripper = cell_->gripper_status();
  f.gripper_state = gripper.value("state", std::string("?"));
  f.gripper_ready = cell_->gripper_ready();
  f.gripper_fast_stop = gripper.value("fast_stop", false);
  f.gripper_limits_fault = f.gripper_state.rfind("limits fault", 0) == 0;
  if (gripper.contains("homing_error") && gripper["homing_error"].is_string()) {
    f.homing_error = gripper["homing_error"].get<std::string>();
  }
  f.gripper_busy = bridge_.gripper_busy() || opening_->busy();
  f.arm_returning = explorer_->recovery() == explorer::Explorer::Recovery::kReturning;
  for (std::size_t i = 0; i < 2; ++i) {
    f.fingers[i].name = cell_->finger_name(i);
    f.fingers[i].delivering = cell_->finger(i).latest().valid;
    f.fingers[i].state = tactile::to_string(cell_->finger(i).state());
  }
  return f;
}

// The wait is announced to subscribers ("waiting" notifications, one each time what it waits for
// changes: palpactl explore prints them) and shown in `status` (waiting_status).
void RunController::start_waiting(const explorer::ExploreRequest& request, Responder respond,
                                  bool wait_for_cell, const Readiness& readiness) {
  state_.apply(RunEvent::kCellNotReady, readiness.what);
  waiting_request_ = request;
  waiting_respond_.emplace(std::move(respond));
  waiting_for_cell_ = wait_for_cell;
  waiting_for_ = readiness.what;
  waiting_since_ = std::chrono::steady_clock::now();
  spdlog::info("explore: waiting for {} before the run starts (up to {} ms)", waiting_for_,
               config_.explorer.cell_wait_ms);
  subscribers_.publish("waiting", waiting_status());
  app_.refresh_status();
  arm_cell_check();
}

void RunController::arm_cell_check() {
  cycles_at_check_ = bridge_.cycles();
  cell_wait_timer_.expires_after(CycleBridge::kCellCheck);
  cell_wait_timer_.async_wait([this](error_code ec) {
    if (ec) {
      return;
    }
    if (bridge_.cycles() != cycles_at_check_) {
      arm_cell_check();  // the cycles look at the cell (on_wake): the stream's clock decides
      return;
    }
    resume_waiting_start();
  });
}

void RunController::resume_waiting_start() {
  if (!state_.is(RunPhase::kWaitingForCell)) {
    return;
  }
  const Readiness r = judge_readiness(cell_facts());
  if (r.verdict == Readiness::Verdict::kRefuse) {
    cancel_waiting_start("explore: " + r.what);
    return;
  }
  if (r.verdict == Readiness::Verdict::kReady) {
    state_.apply(RunEvent::kCellReady);
    cell_wait_timer_.cancel();
    std::optional<Responder> respond = std::exchange(waiting_respond_, std::nullopt);
    if (respond) {
      begin_biasing(waiting_request_, std::move(*respond));
    }
    return;
  }
  const auto waited = std::chrono::steady_clock::now() - waiting_since_;
  if (!waiting_for_cell_ && !r.busy) {
    cancel_waiting_start("explore: " + r.refusal);  // a device went away meanwhile
    return;
  }
  if (waited >= std::chrono::milliseconds(config_.explorer.cell_wait_ms)) {
    cancel_waiting_start(fmt::format("explore: waited {:g} s for the cell: {}",
                                     config_.explorer.cell_wait_ms / 1000.0, r.refusal));
    return;
  }
  if (r.what != waiting_for_) {
    waiting_for_ = r.what;
    spdlog::info("explore: waiting for {}", waiting_for_);
    subscribers_.publish("waiting", waiting_status());
  }
  arm_cell_check();
}

void RunController::cancel_waiting_start(const std::string& reason) {
  state_.apply(RunEvent::kCancel);
  cell_wait_timer_.cancel();
  spdlog::warn("{}", reason);
  std::optional<Responder> respond = std::exchange(waiting_respond_, std::nullopt);
  waiting_for_.clear();
  app_.refresh_status();
  if (respond) {
    (*respond)(fail(operation_failed(reason)));
  }
}

json RunController::waiting_status() const {
  if (!state_.is(RunPhase::kWaitingForCell)) {
    return nullptr;
  }
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - waiting_since_).count();
  return json{{"for", waiting_for_},
              {"waited_s", std::round(waited * 10.0) / 10.0},
              {"limit_s", config_.explorer.cell_wait_ms / 1000.0}};
}

// ---- from the biases to the run
// ------------------------------------------------------------------

// Every run re-estimates the fingertip bias at its start (protocols.md §2.6; the fingers are open
// and touch nothing between runs, and the bias drifts), and its capture holds those frames: a
// replay of the run alone then reproduces the wrenches. The explorer starts on the frame that
// completes both biases (on_finger_sample), in a replay on the same frame.
void RunController::begin_biasing(const explorer::ExploreRequest& request, Responder respond) {
  state_.apply(RunEvent::kBiasStarted, request.label.value_or(""));
  biasing_request_ = request;
  waiting_.push_back(std::move(respond));
  // The capture was opened ahead (capture_rotation.hpp). It starts here, between two cycles, with
  // the run note a replay starts from.
  // The pad the run estimates with is fixed here, and kept in its note for a replay.
  run_pad_ =
      replay_pad_ ? *replay_pad_ : run_pad(request.phases, config_.explorer, pad_calibration_);
  run_calibrates_ =
      is_pad_calibration_run(request.phases.empty() ? config_.explorer.phases : request.phases);
  RunNote note;
  note.request = request;
  if (const json pad = to_note_json(run_pad_); !pad.is_null()) {
    note.pad = pad.dump();
  }
  bridge_.note_into(note);
  note.fri = cell_->fri_resume_point();
  capture_->start(note);
  cell_->restart_biases();
  bias_timer_.expires_after(std::chrono::seconds(3));
  bias_timer_.async_wait([this](error_code ec) {
    if (ec || !state_.is(RunPhase::kBiasing)) {
      return;
    }
    cancel_biasing("explore: the fingertip bias was not re-estimated within 3 s (" +
                   cell_->finger_name(0) + " " + tactile::to_string(cell_->finger(0).state()) +
                   ", " + cell_->finger_name(1) + " " +
                   tactile::to_string(cell_->finger(1).state()) + ")");
  });
}

void RunController::replay_run(const RunNote& note, Responder respond) {
  auto pad = run_pad_from_note(note.pad.empty() ? json() : json::parse(note.pad, nullptr, false),
                               config_.explorer);
  if (!pad) {
    respond(fail(operation_failed("replay: the run note's " + pad.error().message)));
    return;
  }
  replay_pad_ = std::move(*pad);
  bridge_.resume(note);
  cell_->resume_fri(note.fri);
  begin_biasing(note.request, std::move(respond));
}

void RunController::on_finger_sample() {
  if (state_.is(RunPhase::kBiasing) && cell_->bias_fresh(0) && cell_->bias_fresh(1)) {
    begin_explorer();
  }
}

void RunController::cancel_biasing(const std::string& reason) {
  state_.apply(RunEvent::kCancel);
  bias_timer_.cancel();
  capture_->discard();
  capture_->prepare();
  spdlog::warn("{}", reason);
  answer_waiting(fail(operation_failed(reason)));
}

void RunController::begin_explorer() {
  bias_timer_.cancel();
  const explorer::ExploreRequest request = biasing_request_;
  if (auto s = explorer_->start(request); !s) {
    cancel_biasing("explore: " + s.error().message);
    return;
  }
  // The explorer runs from the next cycle on; the store's commit of the new run waits on the disk,
  // so it happens on the worker and the run's first samples are written once it has its id.
  state_.apply(RunEvent::kExplorerStarted);
  store::RunStart start;
  start.label = request.label;
  start.configuration = to_yaml(config_);
  start.header = explorer_->trace().header;
  start.header.source = std::string("palpad ") + PALPA_VERSION;
  if (!run_pad_.own_calibration) {
    start.header.pad = run_pad_.pad;  // the export estimates with the run's pad
  }
  start.capture_path = capture_->path();
  worker_.post([this, start] {
    auto id = store_->begin_run(start);
    app_.inbox().post([this, id] { on_run_begun(id); });
  });
}

void RunController::on_run_begun(const Result<std::int64_t>& id) {
  CycleBridge::Mailbox& m = bridge_.mailbox();
  if (!id) {
    const std::string reason = "store: " + id.error().message;
    state_.apply(RunEvent::kCreationFailed, reason);
    explorer_->abort(reason);
    capture_->drop();
    capture_->prepare();
    answer_waiting(fail(operation_failed("explore: " + reason)));
    m.finished_pending = false;
    state_.settle(explorer_->running());
    return;
  }
  state_.run_created(*id);
  // What the explorer recorded while the run was being created, in its order.
  const estimation::Trace& trace = explorer_->trace();
  bridge_.store_recorded(trace);
  const std::string& capture_path = capture_->path();
  spdlog::info("run {}: exploring{}{}", *id,
               trace.header.label ? " " + *trace.header.label : std::string(),
               capture_path.empty() ? std::string() : ", capture " + capture_path);
  subscribers_.publish("run",
                       json{{"run_id", *id}, {"status", "running"}, {"capture", capture_path}});
  app_.refresh_status();
  if (m.finished_pending || m.phase_end_pending || m.phase_noted > 0) {
    bridge_.wake();
  }
}

// ---- the run's end
// -------------------------------------------------------------------------------

void RunController::end_run(explorer::RunStatus status, std::string reason) {
  const std::optional<std::int64_t> run_id = state_.run_id();
  if (!state_.is(RunPhase::kRunning) || !run_id) {
    return;
  }
  state_.apply(RunEvent::kRunEnding, "run " + std::to_string(*run_id));
  capture_->stop_recording();
  if (status == explorer::RunStatus::kAborted) {
    spdlog::warn("run {}: aborted: {}", *run_id, reason);
  } else {
    spdlog::info("run {}: finished", *run_id);
  }
  estimate_in_background(*run_id, true, store_status(status),
                         status == explorer::RunStatus::kAborted
                             ? std::optional<std::string>(std::move(reason))
                             : std::nullopt);
}

void RunController::estimate_in_background(std::int64_t run_id, bool final_estimate,
                                           store::RunStatus status,
                                           std::optional<std::string> reason) {
  // The completed part of the run, estimated on the worker. Its samples are copied there too: on
  // this thread, which also answers the FRI controller, a copy of megabytes (and the page faults
  // of its new storage) took longer than a cycle at a phase end, and the controller ended
  // commanding. The view stays valid: no run starts before this job's answer has come back.
  RunFinisher::Job job;
  job.run_id = run_id;
  job.final_estimate = final_estimate;
  job.status = status;
  job.reason = std::move(reason);
  job.view =
      std::make_shared<explorer::Explorer::CompletedTraceView>(explorer_->completed_trace_view());
  if (final_estimate) {
    job.recorder = capture_->take();
  }
  job.label = explorer_->trace().header.label;
  job.plan_warnings = explorer_->plan_warnings();  // the worker does not read the explorer
  job.pad = run_pad_;
  job.pad_calibration = run_calibrates_;
  finisher_->finish(std::move(job), *store_,
                    [this](RunFinisher::Outcome outcome) { on_estimated(std::move(outcome)); });
}

void RunController::on_estimated(RunFinisher::Outcome outcome) {
  explorer_->set_estimate(outcome.estimate);
  if (!outcome.final_estimate) {
    subscribers_.publish("progress", progress());
    return;
  }
  json& result = outcome.result;
  if (outcome.calibration) {
    pad_calibration_ = std::move(outcome.calibration);  // every later run uses it
  }
  if (!outcome.stored) {
    result["warnings"].push_back("store: " + outcome.stored.error().message);
    spdlog::error("run {}: store: {}", outcome.run_id, outcome.stored.error().message);
  }
  last_result_ = result;
  answer_waiting(result);
  subscribers_.publish("run", json{{"run_id", outcome.run_id},
                                   {"status", result.value("status", std::string())},
                                   {"reason", result.value("reason", json())}});
  state_.apply(RunEvent::kEndWritten, "run " + std::to_string(outcome.run_id));
  state_.settle(explorer_->running());
  capture_->prepare();
  app_.refresh_status();
}

void RunController::answer_waiting(const RpcResult& result) {
  for (auto& respond : waiting_) {
    respond(result);
  }
  waiting_.clear();
}

// ---- what the socket methods forward to
// ----------------------------------------------------------

RpcResult RunController::abort(std::string reason, const CallContext& ctx) {
  if (state_.is(RunPhase::kWaitingForCell)) {
    cancel_waiting_start("explore: aborted before the start: " + reason);
    return json{{"run_id", nullptr}, {"aborting", true}, {"reason", reason}};
  }
  if (state_.is(RunPhase::kBiasing)) {
    cancel_biasing("explore: aborted before the start: " + reason);
    return json{{"run_id", nullptr}, {"aborting", true}, {"reason", reason}};
  }
  if (!explorer_->running()) {
    return fail(operation_failed("abort: no exploration is running"));
  }
  if (ctx.peer) {
    const auto c = ctx.peer->credentials();
    reason += " (pid " + std::to_string(c.pid) + ", uid " + std::to_string(c.uid) + ")";
  }
  explorer_->abort(reason);
  const std::optional<std::int64_t> run_id = state_.run_id();
  return json{
      {"run_id", run_id ? json(*run_id) : json(nullptr)}, {"aborting", true}, {"reason", reason}};
}

void RunController::publish_guard_state() {
  // The "guard" notification (docs/interfaces.md): a stop, with its detail, or its acknowledgement.
  const fri::CommandGuard& guard = cell_->arm().guard();
  json params{{"stopped", guard.stopped()}};
  if (guard.stopped()) {
    params["reason"] = fri::describe(guard.stop_detail());
    spdlog::error("fri: command guard stopped: {}; commands held until palpactl ack-fault",
                  params["reason"].get<std::string>());
  }
  subscribers_.publish("guard", params);
  app_.refresh_status();
}

void RunController::acknowledge_gripper_fault(bool release, const CallContext& ctx,
                                              const Responder& respond) {
  // ack_fault covers the FRI command guard too: a stop holds every command until acknowledged.
  if (!state_.busy() && cell_->arm().guard().stopped()) {
    spdlog::warn("fri: acknowledging the command guard stop ({})",
                 fri::describe(cell_->arm().guard().stop_detail()));
    cell_->arm().clear_guard_stop();
    publish_guard_state();
    app_.refresh_status();
    const wsg50::GripperState& g = cell_->gripper().state();
    if (!g.fast_stop && cell_->gripper_ready()) {
      respond(json{{"acknowledged", true},
                   {"guard", "cleared"},
                   {"homed", true},
                   {"message", "FRI command guard stop acknowledged"}});
      return;
    }
  }
  daemon::acknowledge_gripper_fault(app_, *cell_, state_.busy(), release, ctx, respond);
}

void RunController::recognize(std::int64_t run_id, const Responder& respond) {
  finisher_->recognize_stored(*store_, run_id, respond);
}

void RunController::answer_from_worker(Responder respond,
                                       std::function<RpcResult(store::Store&)> work) {
  worker_.post([this, respond = std::move(respond), work = std::move(work)]() mutable {
    // Serialised here, not on the io thread: an export's answer is megabytes (issue 16 item 5).
    PreparedAnswer answer = respond.prepare(work(*store_));
    app_.inbox().post([respond = std::move(respond), answer = std::move(answer)]() mutable {
      respond(std::move(answer));
    });
  });
}

// ---- what the status sections read
// ---------------------------------------------------------------

json RunController::progress() const {
  return progress_json(explorer_->progress(), state_.run_id());
}

json RunController::pad_calibration_status() const {
  return calibration_status(pad_calibration_, config_.explorer, std::chrono::system_clock::now());
}

json RunController::next_status() const {
  NextStepFacts f;
  f.cell = cell_facts();
  f.run_busy = state_.busy();
  if (state_.is(RunPhase::kWaitingForCell)) {
    f.waiting_for = waiting_for_;
  }
  f.recovery = explorer_->recovery();
  if (!last_result_.is_null()) {
    f.last_status = last_result_.value("status", std::string());
    if (const json reason = last_result_.value("reason", json()); reason.is_string()) {
      f.last_reason = reason.get<std::string>();
    }
  }
  f.gripper_holds = cell_->gripper().state().force.value > config_.explorer.contact_threshold;
  f.pad_calibrated = pad_calibration_.has_value();
  return next_step(f);
}

json RunController::explorer_status() const {
  json j = progress();
  j["store"] = {{"database", config_.store.database.string()},
                {"dropped", bridge_.store_dropped()},
                {"gripper_commands_dropped", bridge_.gripper_dropped()}};
  if (store_) {
    const auto s = store_->stats();
    j["store"]["written"] = s.written;
    j["store"]["write_errors"] = s.write_errors;
  }
  if (json capture = capture_->status(); !capture.is_null()) {
    j["capture"] = std::move(capture);
  }
  if (!last_result_.is_null()) {
    j["last_run"] = {{"run_id", last_result_.value("run_id", json())},
                     {"status", last_result_.value("status", json())},
                     {"reason", last_result_.value("reason", json())}};
  }
  return j;
}

}  // namespace palpa::daemon
