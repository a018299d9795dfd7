#include "daemon/exploration/exploration_service.hpp"

#include <unistd.h>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <cstring>
#include <sstream>

#include "daemon/background_thread.hpp"
#include "capture/pcapng.hpp"
#include "daemon/explorer/run_estimate.hpp"
#include "estimation/estimate_json.hpp"
#include "daemon/recognition_model.hpp"
#include "estimation/recognition/recognition_json.hpp"

namespace palpa::daemon {

using nlohmann::json;

namespace {

constexpr std::array<estimation::Phase, 5> kPhases{
    estimation::Phase::kPadCalibration, estimation::Phase::kContact, estimation::Phase::kRotate,
    estimation::Phase::kSqueeze, estimation::Phase::kSlide};

std::optional<estimation::Phase> phase_from_name(const std::string& name) {
  for (auto p : kPhases) {
    if (name == estimation::to_string(p)) {
      return p;
    }
  }
  return std::nullopt;
}

store::RunStatus store_status(explorer::RunStatus s) {
  return s == explorer::RunStatus::kCompleted ? store::RunStatus::kFinished
                                               : store::RunStatus::kAborted;
}

}  // namespace

json run_result_json(const store::RunInfo& run, const json& estimate) {
  json out = estimate.is_object() ? estimate : json::object();
  out["trace"] = "run " + std::to_string(run.id);
  out["run_id"] = run.id;
  out["label"] = run.label ? json(*run.label) : json(nullptr);
  out["status"] = store::to_string(run.status);
  out["reason"] = run.reason ? json(*run.reason) : json(nullptr);
  out["capture"] = run.capture_path.empty() ? json(nullptr) : json(run.capture_path);
  out["started"] = run.started;
  out["ended"] = run.ended ? json(*run.ended) : json(nullptr);
  for (const char* key : {"mass", "com", "pad", "stiffness", "friction"}) {
    if (!out.contains(key)) {
      out[key] = nullptr;
    }
  }
  if (!out.contains("warnings")) {
    out["warnings"] = json::array();
  }
  out["recognition"] = nullptr;
  if (run.recognition_json) {
    json r = json::parse(*run.recognition_json, nullptr, false);
    if (r.is_object()) {
      out["recognition"] = std::move(r);
    }
  }
  return out;
}

Result<std::int64_t, RpcError> parse_recognize_params(const json& params) {
  if (!params.is_object() || params.size() != 1 || !params.contains("run") ||
      !params["run"].is_number_integer()) {
    return fail(invalid_params("recognize: params must be {\"run\": integer}"));
  }
  return params["run"].get<std::int64_t>();
}

Result<explorer::ExploreRequest, RpcError> parse_explore_params(const json& params) {
  explorer::ExploreRequest request;
  if (params.is_null()) {
    return request;
  }
  if (!params.is_object()) {
    return fail(invalid_params("explore: params must be an object"));
  }
  for (const auto& [key, value] : params.items()) {
    if (key == "label") {
      if (!value.is_string() || value.get<std::string>().empty()) {
        return fail(invalid_params("explore: label must be a non-empty string"));
      }
      request.label = value.get<std::string>();
    } else if (key == "phases") {
      if (!value.is_array()) {
        return fail(invalid_params("explore: phases must be an array of phase names"));
      }
      for (const auto& p : value) {
        auto phase = p.is_string() ? phase_from_name(p.get<std::string>()) : std::nullopt;
        if (!phase) {
          return fail(invalid_params(
              "explore: phases: unknown phase " + p.dump() +
              " (pad_calibration, contact, rotate, squeeze, slide)"));
        }
        request.phases.push_back(*phase);
      }
    } else {
      return fail(invalid_params("explore: unknown parameter \"" + key + "\""));
    }
  }
  return request;
}

ExplorationService::ExplorationService(App& app)
    : app_(app),
      config_(app.config()),
      options_(explorer::options_from_config(app.config())),
      bias_timer_(app.io()),
      gripper_wait_timer_(app.io()),
      stream_watch_(app.io()) {
  init(std::nullopt);
}

ExplorationService::ExplorationService(App& app, transport::ReplaySet replay)
    : app_(app),
      config_(app.config()),
      options_(explorer::options_from_config(app.config())),
      bias_timer_(app.io()),
      gripper_wait_timer_(app.io()),
      stream_watch_(app.io()) {
  init(std::move(replay));
}

void ExplorationService::init(std::optional<transport::ReplaySet> replay) {
  finished_reason_.reserve(256);
  auto model = load_recognition_model(config_.recognition);
  if (!model) {
    throw ConfigError(model.error().message);
  }
  recognizer_ = std::move(*model);
  explorer_ = std::make_unique<explorer::Explorer>(options_, *this, *this);
  cell_ = replay ? std::make_unique<Cell>(app_.io(), config_, *this, std::move(*replay))
                 : std::make_unique<Cell>(app_.io(), config_, *this);
  // A run waiting for the fingertips' fresh bias starts on the frame that completes it.
  for (std::size_t i = 0; i < 2; ++i) {
    cell_->finger(i).on_sample([this](const tactile::FingerSample&) { on_finger_sample(); });
  }
  register_methods();
  worker_ = std::thread([this] {
    leave_realtime();
    worker_loop();
  });
}

ExplorationService::~ExplorationService() {
  {
    std::lock_guard lock(jobs_mutex_);
    worker_stop_ = true;
  }
  jobs_cv_.notify_all();
  if (worker_.joinable()) {
    worker_.join();
  }
}

Status ExplorationService::start() {
  std::error_code ec;
  std::filesystem::create_directories(config_.store.database.parent_path(), ec);
  auto store = store::Store::open(config_.store.database);
  if (!store) {
    return fail("store: " + config_.store.database.string() + ": " + store.error().message);
  }
  store_ = std::move(*store);
  if (config_.store.capture) {
    std::filesystem::create_directories(config_.store.capture_dir, ec);
    if (ec) {
      return fail("store.capture_dir: " + config_.store.capture_dir.string() + ": " + ec.message());
    }
  }
  if (auto s = cell_->start(); !s) {
    return s;
  }
  watch_stream();
  prepare_recorder();
  app_.on_stop([this] { stop("daemon stopping"); });
  return {};
}

void ExplorationService::stop(const std::string& reason) {
  if (biasing_) {
    cancel_biasing("explore: " + reason);
  }
  if (explorer_->running() || run_id_) {
    explorer_->abort(reason);
    end_run(explorer::RunStatus::kAborted, reason);
  }
  stream_watch_.cancel();
  // Wait for the run's end to be written before the devices and the loop go.
  post_job([] {});
  {
    std::unique_lock lock(jobs_mutex_);
    jobs_cv_.wait_for(lock, std::chrono::seconds(10), [this] { return jobs_.empty(); });
  }
  cell_->stop();
  // The capture opened for a next run that will not come.
  if (spare_recorder_) {
    const std::filesystem::path unused = spare_recorder_->path();
    (void)spare_recorder_->close();
    spare_recorder_.reset();
    std::error_code remove_error;
    std::filesystem::remove(unused, remove_error);
  }
}

// ---- the cycle -----------------------------------------------------------------------------------

std::optional<fri::JointArray> ExplorationService::on_cycle(const fri::RobotState& state) noexcept {
  ++cycles_;
  // Gripper completions at the cycle the capture fixes (gripper_completions.hpp), before the
  // explorer's cycle looks at them.
  gripper_completions_.cycle_started(cycles_, cell_->gripper_reads());
  gripper_completions_.take_due(cycles_, [this](const GripperCompletions::Completion& c) {
    hand_over_gripper_done(c.id, c.ok, c.text());
  });
  session_state_ = state.session_state;
  const double dt = state.sample_time > 0.0 ? state.sample_time
                                            : 1e-3 * static_cast<double>(config_.fri.send_period_ms);
  clock_ += dt;
  // Every cycle, running or not: the explorer plans a run from the latest measured joints.
  explorer::CycleInput in;
  in.t = clock_;
  in.dt = dt;
  if (state.message.measured_joint_position) {
    const auto& q = *state.message.measured_joint_position;
    for (std::size_t j = 0; j < q.size(); ++j) {
      in.q[static_cast<Eigen::Index>(j)] = q[j];
    }
  }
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
  in.commanding = state.session_state == fri::SessionState::kCommandingActive &&
                  state.message.measured_joint_position.has_value() && quality_ok;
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
  in.gripper.connected = g.connection == wsg50::ConnectionState::kConnected && cell_->gripper_ready();
  in.gripper.fault = g.fast_stop || g.connection == wsg50::ConnectionState::kFaulted;
  in.gripper.busy = gripper_busy_ > 0;
  const bool finished_before = finished_pending_;
  const explorer::CycleOutput out = explorer_->cycle(in);
  if (finished_pending_ && !finished_before) {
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

void ExplorationService::wake() noexcept {
  if (wake_posted_) {
    return;
  }
  wake_posted_ = true;
  asio::post(app_.io(), WakeHandler{this});
}

void ExplorationService::command(const explorer::GripperCommand& command) noexcept {
  if (gripper_queued_ < gripper_queue_.size()) {
    gripper_queue_[gripper_queued_++] = command;
    // Busy from the commanding cycle on, not from when the posted handler sends it: the next
    // cycles' input then does not depend on the handler's turn, and a replay reproduces it.
    ++gripper_busy_;
  } else {
    ++gripper_dropped_;
  }
  wake();
}

void ExplorationService::sample(const estimation::Sample& sample) noexcept {
  if (run_id_ && !store_->append_sample(*run_id_, sample)) {
    ++store_dropped_;
  }
}

void ExplorationService::event(const estimation::Event& event) noexcept {
  if (run_id_ && !store_->append_event(*run_id_, event)) {
    ++store_dropped_;
  }
  if (event.phase && phase_noted_ < phase_notes_.size() &&
      (event.kind == estimation::EventKind::kPhaseStart ||
       event.kind == estimation::EventKind::kPhaseEnd ||
       event.kind == estimation::EventKind::kAbort)) {
    PhaseNote& note = phase_notes_[phase_noted_++];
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

void ExplorationService::progress(const explorer::Progress&) noexcept {
  progress_dirty_ = true;
  wake();
}

void ExplorationService::phase_ended(estimation::Phase) noexcept {
  phase_end_pending_ = true;
  wake();
}

void ExplorationService::finished(const explorer::RunOutcome& outcome) noexcept {
  finished_pending_ = true;
  finished_status_ = outcome.status;
  finished_reason_.assign(outcome.reason.data(),
                          std::min(outcome.reason.size(), finished_reason_.capacity()));
  wake();
}

// ---- off the cycle -------------------------------------------------------------------------------

void ExplorationService::on_wake() {
  wake_posted_ = false;
  if (finished_pending_ && !starting_) {
    // The run's capture ends with its last cycle: what the run's end sends (the gripper opening)
    // is not part of it, whenever the writes complete; a replay stops comparing at the same point.
    cell_->set_recorder(nullptr);
  }
  for (std::size_t i = 0; i < gripper_queued_; ++i) {
    run_gripper_command(gripper_queue_[i]);
  }
  gripper_queued_ = 0;
  // A run's first phase can start before the store has given the run its id (on_run_begun):
  // its notes wait for the id, so that the log and the subscribers see which run they are of.
  for (std::size_t i = 0; !starting_ && i < phase_noted_; ++i) {
    const PhaseNote& note = phase_notes_[i];
    json params = {{"run_id", run_id_ ? json(*run_id_) : json(nullptr)},
                   {"event", estimation::to_string(note.kind)},
                   {"phase", estimation::to_string(note.phase)}};
    if (note.reason[0] != '\0') {
      params["reason"] = std::string(note.reason.data());
    }
    spdlog::info("run {}: {} {}{}", run_id_.value_or(0), estimation::to_string(note.kind),
                 estimation::to_string(note.phase),
                 note.reason[0] != '\0' ? std::string(": ") + note.reason.data() : std::string());
    publish("phase", params);
  }
  if (!starting_) {
    phase_noted_ = 0;
  }
  if (progress_dirty_) {
    progress_dirty_ = false;
    publish("progress", progress_json());
    app_.refresh_status();
  }
  if (phase_end_pending_ && run_id_) {
    phase_end_pending_ = false;
    estimate_in_background(*run_id_, false, store::RunStatus::kRunning, std::nullopt);
  }
  if (finished_pending_ && !starting_) {
    finished_pending_ = false;
    end_run(finished_status_, finished_reason_);
  }
  resume_waiting_start();
}

void ExplorationService::hand_over_gripper_done(std::uint32_t id, bool ok, std::string_view message) {
  --gripper_busy_;
  explorer_->on_gripper_done(id, ok, message);
  if (start_waiting_ && gripper_busy_ == 0) {
    wake();  // the waiting run starts off the cycle
  }
}

void ExplorationService::run_gripper_command(const explorer::GripperCommand& c) {
  wsg50::Session& g = cell_->gripper();
  auto done = [this, id = c.id](wsg50::GripperResult<void> r) {
    const std::string message = r ? std::string() : r.error().describe();
    // Not at once: at the FRI cycle the capture fixes, so that a replay hands it over at the same
    // cycle (gripper_completions.hpp).
    const std::uint64_t late_before = gripper_completions_.late();
    if (!gripper_completions_.add(id, static_cast<bool>(r), message, cell_->gripper_reads())) {
      spdlog::warn("gripper: more than {} command completions pending; one handed over at once",
                   GripperCompletions::kCapacity);
      hand_over_gripper_done(id, static_cast<bool>(r), message);
    } else if (gripper_completions_.late() != late_before) {
      spdlog::warn("gripper: command {} completed more than an FRI cycle after its answer was read; a "
                   "replay of this run may hand it over at another cycle",
                   id);
    }
  };
  switch (c.kind) {
    case explorer::GripperCommandKind::kMove:
      g.move(c.width, c.speed, done);
      break;
    case explorer::GripperCommandKind::kGrasp:
      g.grasp(c.width, c.speed, c.force > 0.0 ? std::optional<double>(c.force) : std::nullopt, done);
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

void ExplorationService::watch_stream() {
  stream_watch_.expires_after(std::chrono::milliseconds(config_.fri.timeout_ms));
  stream_watch_.async_wait([this](error_code ec) {
    if (ec) {
      return;
    }
    const bool silent = cycles_ == cycles_at_last_watch_;
    cycles_at_last_watch_ = cycles_;
    stream_silent_ = silent;
    if (silent && explorer_->running() && run_id_ && !ending_) {
      // No monitoring message, hence no cycle: the explorer cannot see it, so the service ends the
      // run (the controller stops the arm itself when its client goes quiet, protocols.md §3.7).
      const std::string reason = "FRI stream lost: no monitoring message for " +
                                 std::to_string(config_.fri.timeout_ms) + " ms";
      explorer_->abort(reason);
      end_run(explorer::RunStatus::kAborted, reason);
    }
    watch_stream();
  });
}

bool ExplorationService::busy_with_run() const {
  return start_waiting_ || biasing_ || starting_ || run_id_ || explorer_->running();
}

void ExplorationService::start_run(const explorer::ExploreRequest& request, Responder respond) {
  if (start_waiting_) {
    respond(fail(operation_failed("explore: another exploration is about to start (waiting for the gripper's "
                                  "command to complete); palpactl abort stops it")));
    return;
  }
  if (busy_with_run()) {
    respond(fail(operation_failed("an exploration is already running (run " +
                                  std::to_string(run_id_.value_or(0)) + "); palpactl abort stops it")));
    return;
  }
  // A run needs the arm: without the controller's stream, or with its FRI session closed, the
  // explorer could only wait for it and abort; the request is refused instead. (A session on its
  // way to commanding is waited for, up to explorer.start_timeout.)
  if (cycles_ == 0 || stream_silent_) {
    respond(fail(operation_failed(
        "explore: no FRI monitoring message from the robot controller " +
        std::string(cycles_ == 0 ? "yet" : "for " + std::to_string(config_.fri.timeout_ms) + " ms") +
        " (is the robot application's FRI session open towards this PC?); palpactl status shows the devices")));
    return;
  }
  if (session_state_ == fri::SessionState::kIdle) {
    respond(fail(operation_failed(
        "explore: the robot controller's FRI session is IDLE (closed); the robot application must "
        "open it in commanding mode")));
    return;
  }
  if (!cell_->gripper_ready()) {
    respond(fail(operation_failed("explore: the gripper is not ready (" +
                                  cell_->gripper_status().value("state", std::string("?")) +
                                  "); palpactl status shows the devices")));
    return;
  }
  for (std::size_t i = 0; i < 2; ++i) {
    if (!cell_->finger(i).latest().valid) {
      respond(fail(operation_failed("explore: " + cell_->finger_name(i) + " is not delivering (" +
                                    tactile::to_string(cell_->finger(i).state()) +
                                    "); palpactl status shows the devices")));
      return;
    }
  }
  if (gripper_busy_ > 0) {
    // Its answer would come inside the new run's capture, to a request a replay never sent: the
    // run starts once it is done (the previous run's end opens the gripper, which takes a second
    // or two after its result is out), or is refused after kGripperWait.
    wait_for_gripper(request, std::move(respond));
    return;
  }
  begin_biasing(request, std::move(respond));
}

void ExplorationService::wait_for_gripper(const explorer::ExploreRequest& request, Responder respond) {
  start_waiting_ = true;
  waiting_request_ = request;
  waiting_respond_.emplace(std::move(respond));
  spdlog::info("explore: waiting for the gripper's command to complete before the run starts");
  gripper_wait_timer_.expires_after(kGripperWait);
  gripper_wait_timer_.async_wait([this](error_code ec) {
    if (ec || !start_waiting_) {
      return;
    }
    cancel_waiting_start("explore: the gripper was still carrying out a command after " +
                         std::to_string(kGripperWait.count()) + " s (palpactl status shows it)");
  });
}

void ExplorationService::resume_waiting_start() {
  if (!start_waiting_ || gripper_busy_ > 0) {
    return;
  }
  start_waiting_ = false;
  gripper_wait_timer_.cancel();
  std::optional<Responder> respond = std::exchange(waiting_respond_, std::nullopt);
  if (respond) {
    start_run(waiting_request_, std::move(*respond));  // everything checked again
  }
}

void ExplorationService::cancel_waiting_start(const std::string& reason) {
  start_waiting_ = false;
  gripper_wait_timer_.cancel();
  spdlog::warn("{}", reason);
  std::optional<Responder> respond = std::exchange(waiting_respond_, std::nullopt);
  if (respond) {
    (*respond)(fail(operation_failed(reason)));
  }
}

// Every run re-estimates the fingertip bias at its start (protocols.md §2.6; the fingers are open
// and touch nothing between runs, and the bias drifts), and its capture holds those frames: a
// replay of the run alone then reproduces the wrenches. The explorer starts on the frame that
// completes both biases (on_finger_sample), in a replay on the same frame.
void ExplorationService::begin_biasing(const explorer::ExploreRequest& request, Responder respond) {
  biasing_ = true;
  biasing_request_ = request;
  waiting_.push_back(std::move(respond));
  ending_ = false;
  capture_path_.clear();
  // The capture was opened ahead (prepare_recorder): opening one zeroes its queue, tens of ms the
  // cycle cannot wait. It starts here, between two cycles, with the run note a replay starts from.
  if (spare_recorder_) {
    recorder_ = std::move(spare_recorder_);
    capture_path_ = recorder_->path().string();
    RunNote note;
    note.request = request;
    note.clock = clock_;
    note.quality_low_since = quality_low_since_;
    note.fri = cell_->fri_resume_point();
    recorder_->annotate(to_comment(note));
    cell_->set_recorder(recorder_.get());
  } else if (config_.store.capture) {
    spdlog::error("run without a capture: {}", recorder_error_.empty() ? "not ready yet" : recorder_error_);
  }
  cell_->restart_biases();
  bias_timer_.expires_after(std::chrono::seconds(3));
  bias_timer_.async_wait([this](error_code ec) {
    if (ec || !biasing_) {
      return;
    }
    cancel_biasing("explore: the fingertip bias was not re-estimated within 3 s (" + cell_->finger_name(0) +
                   " " + tactile::to_string(cell_->finger(0).state()) + ", " + cell_->finger_name(1) + " " +
                   tactile::to_string(cell_->finger(1).state()) + ")");
  });
}

void ExplorationService::replay_run(const RunNote& note, Responder respond) {
  clock_ = note.clock;
  quality_low_since_ = note.quality_low_since;
  cell_->resume_fri(note.fri);
  begin_biasing(note.request, std::move(respond));
}

void ExplorationService::on_finger_sample() {
  if (biasing_ && cell_->bias_fresh(0) && cell_->bias_fresh(1)) {
    begin_explorer();
  }
}

void ExplorationService::cancel_biasing(const std::string& reason) {
  biasing_ = false;
  bias_timer_.cancel();
  cell_->set_recorder(nullptr);
  if (recorder_) {
    post_job([recorder = std::move(recorder_)] {
      const std::filesystem::path unused = recorder->path();
      (void)recorder->close();
      std::error_code ignored;
      std::filesystem::remove(unused, ignored);
    });
    capture_path_.clear();
  }
  prepare_recorder();
  spdlog::warn("{}", reason);
  for (auto& respond : waiting_) {
    respond(fail(operation_failed(reason)));
  }
  waiting_.clear();
}

void ExplorationService::begin_explorer() {
  biasing_ = false;
  bias_timer_.cancel();
  const explorer::ExploreRequest request = biasing_request_;
  if (auto s = explorer_->start(request); !s) {
    cancel_biasing("explore: " + s.error().message);
    return;
  }
  // The explorer runs from the next cycle on; the store's commit of the new run waits on the disk,
  // so it happens on the worker and the run's first samples are written once it has its id.
  starting_ = true;
  store::RunStart start;
  start.label = request.label;
  start.configuration = to_yaml(config_);
  start.header = explorer_->trace().header;
  start.header.source = std::string("palpad ") + PALPA_VERSION;
  start.capture_path = capture_path_;
  post_job([this, start] {
    auto id = store_->begin_run(start);
    asio::post(app_.io(), [this, id] { on_run_begun(id); });
  });
}

void ExplorationService::prepare_recorder() {
  if (!config_.store.capture || spare_recorder_) {
    return;
  }
  const std::uint64_t n = ++runs_started_;
  post_job([this, n] {
    const auto now = std::chrono::system_clock::now();
    const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
    std::tm utc{};
    gmtime_r(&seconds, &utc);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
    capture::RecorderOptions ro;
    ro.path = config_.store.capture_dir /
              ("run-" + std::string(stamp) + "-" + std::to_string(::getpid()) + "-" +
               std::to_string(n) + ".pcapng");
    // Room for the recorded result appended at the run's end (at least 1 MiB is configured).
    ro.max_bytes = config_.store.capture_max_bytes - capture::pcapng::kStatisticsBlockMaxBytes;
    ro.links = capture_links(config_);
    auto recorder = capture::Recorder::open(ro);
    std::shared_ptr<capture::Recorder> ready;
    std::string error;
    if (recorder) {
      ready = std::move(*recorder);
    } else {
      error = ro.path.string() + ": " + recorder.error().message;
    }
    asio::post(app_.io(), [this, ready, error] {
      recorder_error_ = error;
      if (ready) {
        spare_recorder_ = ready;
      } else {
        spdlog::error("capture {}", error);
      }
    });
  });
}

void ExplorationService::on_run_begun(const Result<std::int64_t>& id) {
  starting_ = false;
  if (!id) {
    const std::string reason = "store: " + id.error().message;
    explorer_->abort(reason);
    cell_->set_recorder(nullptr);
    recorder_.reset();
    prepare_recorder();
    for (auto& respond : waiting_) {
      respond(fail(operation_failed("explore: " + reason)));
    }
    waiting_.clear();
    finished_pending_ = false;
    return;
  }
  run_id_ = *id;
  // What the explorer recorded while the run was being created, in its order.
  const estimation::Trace& trace = explorer_->trace();
  std::size_t next_sample = 0;
  for (const estimation::Event& e : trace.events) {
    while (next_sample < e.sample_index && next_sample < trace.samples.size()) {
      sample(trace.samples[next_sample++]);
    }
    if (!store_->append_event(*run_id_, e)) {
      ++store_dropped_;
    }
  }
  while (next_sample < trace.samples.size()) {
    sample(trace.samples[next_sample++]);
  }
  spdlog::info("run {}: exploring{}{}", *id, trace.header.label ? " " + *trace.header.label : std::string(),
               capture_path_.empty() ? std::string() : ", capture " + capture_path_);
  publish("run", json{{"run_id", *id}, {"status", "running"}, {"capture", capture_path_}});
  app_.refresh_status();
  if (finished_pending_ || phase_end_pending_ || phase_noted_ > 0) {
    wake();
  }
}

void ExplorationService::end_run(explorer::RunStatus status, std::string reason) {
  if (!run_id_ || ending_) {
    return;
  }
  ending_ = true;
  cell_->set_recorder(nullptr);
  if (status == explorer::RunStatus::kAborted) {
    spdlog::warn("run {}: aborted: {}", *run_id_, reason);
  } else {
    spdlog::info("run {}: finished", *run_id_);
  }
  estimate_in_background(*run_id_, true, store_status(status),
                         status == explorer::RunStatus::kAborted
                             ? std::optional<std::string>(std::move(reason))
                             : std::nullopt);
}

void ExplorationService::estimate_in_background(std::int64_t run_id, bool final_estimate,
                                                store::RunStatus status,
                                                std::optional<std::string> reason) {
  // The completed part of the run, estimated on the worker. Its samples are copied there too: on
  // this thread, which also answers the FRI controller, a copy of megabytes (and the page faults
  // of its new storage) took longer than a cycle at a phase end, and the controller ended
  // commanding. The view stays valid: no run starts before this job's answer has come back.
  auto view = std::make_shared<explorer::Explorer::CompletedTraceView>(explorer_->completed_trace_view());
  auto recorder = final_estimate ? std::move(recorder_) : std::shared_ptr<capture::Recorder>();
  const std::optional<std::string> label = explorer_->trace().header.label;
  // The plan's warnings copied here: the worker does not read the explorer.
  std::vector<std::string> plan_warnings = explorer_->plan_warnings();
  post_job([this, run_id, final_estimate, status, reason, view, recorder, label,
            plan_warnings = std::move(plan_warnings)] {
    const estimation::Estimate e =
        explorer::estimate_run(view->build(), options_, plan_warnings, "run " + std::to_string(run_id));
    json estimate = estimation::to_json(e);
    // Recognition of a finished run, with the same estimate; kept with it in the store. An
    // aborted run's estimate lacks what was not measured, so it is not recognised.
    std::optional<std::string> recognition;
    if (final_estimate && recognizer_ && status == store::RunStatus::kFinished) {
      auto r = recognition::recognize_estimate(*recognizer_, e);
      if (r) {
        recognition = recognition::to_json(*r, "run " + std::to_string(run_id)).dump();
        if (r->unknown) {
          spdlog::info("run {}: unknown object (nearest {}, d2 {:.1f} > {:.1f})", run_id, r->nearest,
                       r->distance2, r->bound2);
        } else {
          spdlog::info("run {}: recognised {} (p {:.2f})", run_id, *r->label, r->probability);
        }
      } else {
        estimate["warnings"].push_back("recognition: " + r.error().message);
        spdlog::warn("run {}: not recognised: {}", run_id, r.error().message);
      }
    }
    // The capture closes with the run's result in it, as a replay of it must reproduce it (the
    // notes about the capture itself, added next, are not the run's: a replay records nothing).
    if (recorder) {
      const json recorded = recorded_result(store::to_string(status), reason, label, estimate);
      std::string capture_note;
      if (auto s = recorder->close(); !s) {
        capture_note = "capture: " + s.error().message;
      } else if (auto a = append_recorded_result(recorder->path(), recorded); !a) {
        capture_note = "capture: " + a.error().message;
      }
      const auto st = recorder->stats();
      if (st.dropped_queue_full + st.dropped_size_limit + st.dropped_write_error > 0) {
        capture_note += (capture_note.empty() ? "" : "; ") + std::string("capture incomplete: ") +
                        std::to_string(st.dropped_queue_full) + " queue full, " +
                        std::to_string(st.dropped_size_limit) + " over the size limit, " +
                        std::to_string(st.dropped_write_error) + " write errors";
      }
      if (!capture_note.empty()) {
        estimate["warnings"].push_back(capture_note);
      }
    }
    Status finished;
    json result;
    if (final_estimate) {
      finished = store_->finish_run(run_id, status, reason, estimate.dump(), recognition);
      // The run as stored, read here rather than on the thread that answers FRI.
      auto info = store_->get_run(run_id);
      if (info) {
        result = run_result_json(*info, estimate);
      } else {
        result = estimate;
        result["run_id"] = run_id;
        result["recognition"] =
            recognition ? json::parse(*recognition, nullptr, false) : json(nullptr);
      }
    }
    asio::post(app_.io(), [this, run_id, final_estimate, e, finished, result]() mutable {
      explorer_->set_estimate(e);
      if (!final_estimate) {
        publish("progress", progress_json());
        return;
      }
      if (!finished) {
        result["warnings"].push_back("store: " + finished.error().message);
        spdlog::error("run {}: store: {}", run_id, finished.error().message);
      }
      last_result_ = result;
      for (auto& respond : waiting_) {
        respond(result);
      }
      waiting_.clear();
      publish("run", json{{"run_id", run_id},
                          {"status", result.value("status", std::string())},
                          {"reason", result.value("reason", json())}});
      run_id_.reset();
      ending_ = false;
      prepare_recorder();
      app_.refresh_status();
    });
  });
}

void ExplorationService::recognize_run(std::int64_t run_id, Responder respond) {
  const std::string what = "recognize: run " + std::to_string(run_id) + ": ";
  if (!recognizer_) {
    respond(fail(operation_failed("recognize: no model configured (recognition.model)")));
    return;
  }
  auto info = store_->get_run(run_id);
  if (!info) {
    respond(fail(operation_failed(what + info.error().message)));
    return;
  }
  if (!info->estimate_json) {
    respond(fail(operation_failed(what + "no estimate (the run made none)")));
    return;
  }
  auto estimate = estimation::estimate_from_json(json::parse(*info->estimate_json, nullptr, false));
  if (!estimate) {
    respond(fail(operation_failed(what + "stored estimate unreadable: " + estimate.error().message)));
    return;
  }
  // On the worker, where the model is used after each run: one recognition at a time.
  post_job([this, run_id, what, e = std::move(*estimate), respond] {
    auto r = recognition::recognize_estimate(*recognizer_, e);
    RpcResult answer = r ? RpcResult(recognition::to_json(*r, "run " + std::to_string(run_id)))
                         : RpcResult(fail(operation_failed(what + r.error().message)));
    if (answer) {
      (*answer)["run_id"] = run_id;
    }
    asio::post(app_.io(), [respond, answer = std::move(answer)]() mutable { respond(std::move(answer)); });
  });
}

void ExplorationService::publish(const std::string& method, const json& params) {
  subscribers_.erase(std::remove_if(subscribers_.begin(), subscribers_.end(),
                                    [&](const std::weak_ptr<RpcPeer>& w) {
                                      auto peer = w.lock();
                                      return !peer || !peer->connected() ||
                                             !peer->notify(method, params);
                                    }),
                     subscribers_.end());
}

json ExplorationService::progress_json() const {
  const explorer::Progress p = explorer_->progress();
  json j = {{"run_id", run_id_ ? json(*run_id_) : json(nullptr)},
            {"running", p.running},
            {"phase", p.phase ? json(estimation::to_string(*p.phase)) : json(nullptr)},
            {"step", p.step},
            {"fraction", p.fraction},
            {"phase_index", p.phase_index},
            {"phase_count", p.phase_count}};
  json done = json::array();
  for (auto ph : p.completed) {
    done.push_back(estimation::to_string(ph));
  }
  j["completed"] = done;
  if (p.estimate) {
    j["estimate"] = estimation::to_json(*p.estimate);
  }
  return j;
}

json ExplorationService::explorer_status() const {
  json j = progress_json();
  j["store"] = {{"database", config_.store.database.string()},
                {"dropped", store_dropped_},
                {"gripper_commands_dropped", gripper_dropped_}};
  if (store_) {
    const auto s = store_->stats();
    j["store"]["written"] = s.written;
    j["store"]["write_errors"] = s.write_errors;
  }
  if (recorder_) {
    const auto s = recorder_->stats();
    j["capture"] = {{"path", capture_path_},
                    {"packets", s.packets_written},
                    {"bytes", s.bytes_written},
                    {"dropped", s.dropped_queue_full + s.dropped_size_limit + s.dropped_write_error}};
  }
  if (!last_result_.is_null()) {
    j["last_run"] = {{"run_id", last_result_.value("run_id", json())},
                     {"status", last_result_.value("status", json())},
                     {"reason", last_result_.value("reason", json())}};
  }
  return j;
}

// A WSG 50 in FAST STOP (a TCP drop without the disconnect announcement, e.g. palpad killed, puts
// it there, protocols.md §1.11) refuses every motion, homing too, until it is acknowledged. After
// the acknowledgement the cell homes it, which opens the fingers: with a grip force measured, an
// object may be held and would fall, so the operator must say that it is supported (release).
void ExplorationService::acknowledge_gripper_fault(bool release, const CallContext& ctx, Responder respond) {
  if (busy_with_run()) {
    respond(fail(operation_failed("ack_fault: an exploration is running; palpactl abort stops it first")));
    return;
  }
  const wsg50::GripperState& g = cell_->gripper().state();
  if (g.connection != wsg50::ConnectionState::kConnected) {
    respond(fail(operation_failed("ack_fault: the gripper is not connected (" +
                                  cell_->gripper_status().value("state", std::string("?")) + ")")));
    return;
  }
  if (!g.fast_stop && cell_->gripper_ready()) {
    respond(json{{"acknowledged", false}, {"homed", true},
                 {"message", "the gripper has no FAST STOP or fault to acknowledge"}});
    return;
  }
  const double force = g.force.sequence > 0 ? std::abs(g.force.value) : 0.0;
  if (force > kHeldForce && !release) {
    respond(fail(operation_failed(
        "ack_fault: the gripper measures a grip force of " + fmt::format("{:.1f}", force) +
        " N: it may hold an object, and homing after the acknowledgement opens the fingers. Support "
        "or remove the object, then acknowledge with release (palpactl ack-fault --release)")));
    return;
  }
  std::string who;
  if (ctx.peer) {
    const auto c = ctx.peer->credentials();
    who = " by pid " + std::to_string(c.pid) + ", uid " + std::to_string(c.uid);
  }
  spdlog::warn("gripper: acknowledging FAST STOP / fault{} (grip force {:.1f} N{})", who, force,
               release ? ", release confirmed" : "");
  cell_->acknowledge_gripper_fault([this, respond](Status s) {
    if (!s) {
      respond(fail(operation_failed("ack_fault: " + s.error().message)));
      return;
    }
    app_.refresh_status();
    const bool homed = cell_->gripper_ready();
    respond(json{{"acknowledged", true}, {"homed", homed},
                 {"message", std::string("FAST STOP acknowledged; the gripper is ") +
                                 (homed ? "homed" : "homing")}});
  });
}

// ---- the socket methods --------------------------------------------------------------------------

void ExplorationService::register_methods() {
  MethodRegistry& m = app_.methods();
  m.register_async_method("explore", [this](const json& params, const CallContext&, Responder respond) {
    auto request = parse_explore_params(params);
    if (!request) {
      respond(fail(request.error()));
      return;
    }
    start_run(*request, std::move(respond));
  });
  m.register_async_method("calibrate_pad",
                          [this](const json& params, const CallContext&, Responder respond) {
                            if (auto ok = expect_no_params("calibrate_pad", params); !ok) {
                              respond(fail(ok.error()));
                              return;
                            }
                            explorer::ExploreRequest request;
                            request.phases = {estimation::Phase::kPadCalibration};
                            start_run(request, std::move(respond));
                          });
  m.register_async_method("ack_fault", [this](const json& params, const CallContext& ctx, Responder respond) {
    bool release = false;
    if (params.is_object() && params.contains("release")) {
      if (!params["release"].is_boolean()) {
        respond(fail(invalid_params("ack_fault: release must be true or false")));
        return;
      }
      release = params["release"].get<bool>();
    } else if (!no_params(params)) {
      respond(fail(invalid_params("ack_fault: params must be {\"release\": bool} or absent")));
      return;
    }
    acknowledge_gripper_fault(release, ctx, std::move(respond));
  });
  m.register_method("abort", [this](const json& params, const CallContext& ctx) -> RpcResult {
    std::string reason = "requested over the socket";
    if (params.is_object() && params.contains("reason")) {
      if (!params["reason"].is_string()) {
        return fail(invalid_params("abort: reason must be a string"));
      }
      reason = params["reason"].get<std::string>();
    } else if (!no_params(params)) {
      return fail(invalid_params("abort: params must be {\"reason\": string} or absent"));
    }
    if (start_waiting_) {
      cancel_waiting_start("explore: aborted before the start: " + reason);
      return json{{"run_id", nullptr}, {"aborting", true}, {"reason", reason}};
    }
    if (biasing_) {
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
    return json{{"run_id", run_id_ ? json(*run_id_) : json(nullptr)}, {"aborting", true}, {"reason", reason}};
  });
  m.register_method("subscribe", [this](const json& params, const CallContext& ctx) -> RpcResult {
    if (auto ok = expect_no_params("subscribe", params); !ok) {
      return fail(ok.error());
    }
    if (!ctx.peer) {
      return fail(operation_failed("subscribe: only over a connection"));
    }
    subscribers_.push_back(ctx.peer);
    return json{{"subscribed", true}, {"notifications", {"progress", "phase", "run"}}};
  });
  // The store's reads (a whole run's trace is megabytes of text) are done on the worker, not on
  // the thread that answers FRI: `palpactl export` during a run must not make it late.
  m.register_async_method("runs", [this](const json& params, const CallContext&, Responder respond) {
    if (auto ok = expect_no_params("runs", params); !ok) {
      respond(fail(ok.error()));
      return;
    }
    answer_from_worker(std::move(respond), [this]() -> RpcResult {
      auto runs = store_->list_runs();
      if (!runs) {
        return fail(operation_failed("runs: store: " + runs.error().message));
      }
      json list = json::array();
      for (const auto& r : *runs) {
        list.push_back({{"run_id", r.id},
                        {"label", r.label ? json(*r.label) : json(nullptr)},
                        {"started", r.started},
                        {"ended", r.ended ? json(*r.ended) : json(nullptr)},
                        {"status", store::to_string(r.status)},
                        {"reason", r.reason ? json(*r.reason) : json(nullptr)},
                        {"samples", r.samples},
                        {"events", r.events},
                        {"capture", r.capture_path.empty() ? json(nullptr) : json(r.capture_path)}});
      }
      return json{{"runs", list}};
    });
  });
  auto run_id_param = [](const char* method, const json& params) -> Result<std::int64_t, RpcError> {
    if (!params.is_object() || !params.contains("id") || !params["id"].is_number_integer()) {
      return fail(invalid_params(std::string(method) + ": params must be {\"id\": integer}"));
    }
    return params["id"].get<std::int64_t>();
  };
  m.register_async_method("run", [this, run_id_param](const json& params, const CallContext&, Responder respond) {
    auto id = run_id_param("run", params);
    if (!id) {
      respond(fail(id.error()));
      return;
    }
    answer_from_worker(std::move(respond), [this, id = *id]() -> RpcResult {
      auto info = store_->get_run(id);
      if (!info) {
        return fail(operation_failed("run " + std::to_string(id) + ": " + info.error().message));
      }
      json estimate = json::object();
      if (info->estimate_json) {
        estimate = json::parse(*info->estimate_json, nullptr, false);
        if (estimate.is_discarded()) {
          estimate = json::object();
        }
      }
      return run_result_json(*info, estimate);
    });
  });
  m.register_async_method("recognize", [this](const json& params, const CallContext&, Responder respond) {
    auto id = parse_recognize_params(params);
    if (!id) {
      respond(fail(id.error()));
      return;
    }
    recognize_run(*id, std::move(respond));
  });
  m.register_async_method("export", [this, run_id_param](const json& params, const CallContext&, Responder respond) {
    auto id = run_id_param("export", params);
    if (!id) {
      respond(fail(id.error()));
      return;
    }
    answer_from_worker(std::move(respond), [this, id = *id]() -> RpcResult {
      std::ostringstream out;
      if (auto s = store_->export_trace(id, out); !s) {
        return fail(operation_failed("export " + std::to_string(id) + ": " + s.error().message));
      }
      return json{{"run_id", id}, {"trace", out.str()}};
    });
  });

  StatusBoard& board = app_.status_board();
  board.set_section("phase", [this] {
    const explorer::Progress p = explorer_->progress();
    return p.phase ? json(estimation::to_string(*p.phase)) : json(run_id_ ? "starting" : "idle");
  });
  board.set_section("explorer", [this] { return explorer_status(); });
  board.set_device("arm", [this] { return cell_->arm_status(); });
  board.set_device("gripper", [this] { return cell_->gripper_status(); });
  board.set_device(cell_->finger_name(0), [this] { return cell_->finger_status(0); });
  board.set_device(cell_->finger_name(1), [this] { return cell_->finger_status(1); });
}

// ---- the worker ----------------------------------------------------------------------------------

void ExplorationService::answer_from_worker(Responder respond, std::function<RpcResult()> work) {
  post_job([this, respond = std::move(respond), work = std::move(work)]() mutable {
    RpcResult result = work();
    asio::post(app_.io(), [respond = std::move(respond), result = std::move(result)]() mutable {
      respond(std::move(result));
    });
  });
}

void ExplorationService::post_job(std::function<void()> job) {
  {
    std::lock_guard lock(jobs_mutex_);
    jobs_.push_back(std::move(job));
  }
  jobs_cv_.notify_all();
}

void ExplorationService::worker_loop() {
  std::unique_lock lock(jobs_mutex_);
  for (;;) {
    jobs_cv_.wait(lock, [this] { return worker_stop_ || !jobs_.empty(); });
    if (jobs_.empty()) {
      return;
    }
    auto job = std::move(jobs_.front());
    lock.unlock();
    job();
    lock.lock();
    jobs_.pop_front();
    jobs_cv_.notify_all();
  }
}

}  // namespace palpa::daemon
