// The exploration service: palpad's main job, tying the cell, the explorer, the store and the
// capture together behind the socket methods `explore`, `abort`, `calibrate_pad`, `runs`, `run`,
// `export` and `subscribe` (interfaces.md), and the `explorer` section of `status`.
//
// Threads and the cycle (docs/architecture.md, "Data flow"): the FRI receive handler calls on_cycle(), which
// builds the explorer's input from the latest device samples, runs one explorer cycle and returns
// its joint target to the command guard. What the explorer asks for on that path (gripper commands,
// progress, phase ends, the end of the run) is only noted there; one posted handler with
// preallocated memory picks it up right after the cycle. Estimation, the store's waits and the
// capture's closing run on a worker thread; their results come back to the io_context thread.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "daemon/app.hpp"
#include "capture/recorder.hpp"
#include "daemon/cell/run_note.hpp"
#include "daemon/cell/cell.hpp"
#include "daemon/exploration/gripper_completions.hpp"
#include "daemon/explorer/explorer.hpp"
#include "store/store.hpp"
#include "drivers/fri/handler_memory.hpp"
#include "estimation/recognition/recognizer.hpp"

namespace palpa::daemon {

// The run result of interfaces.md (`explore` and `run` with --json): the estimate's members plus
// run_id, status, reason, capture and recognition (the recognize JSON palpad made after the run,
// or null: no model configured, the run did not finish, or its estimate lacked a feature).
nlohmann::json run_result_json(const store::RunInfo& run, const nlohmann::json& estimate);

// Parses the `recognize` parameters: {"run": integer}.
Result<std::int64_t, RpcError> parse_recognize_params(const nlohmann::json& params);

// Parses the `explore` parameters: {"label": string?, "phases": [names]?}.
Result<explorer::ExploreRequest, RpcError> parse_explore_params(const nlohmann::json& params);

class ExplorationService final : public fri::ExplorerHook,
                                 public explorer::GripperPort,
                                 public explorer::RunSink {
 public:
  // Builds the cell and the explorer from app.config() and registers the methods and status
  // sections. Throws ConfigError for what the configuration cannot give (start-up only).
  explicit ExplorationService(App& app);
  // palpad --replay: the cell on the replay's endpoints instead of the devices.
  ExplorationService(App& app, transport::ReplaySet replay);
  ~ExplorationService() override;
  ExplorationService(const ExplorationService&) = delete;
  ExplorationService& operator=(const ExplorationService&) = delete;

  // Opens the store and starts the cell; an error means palpad cannot run.
  Status start();
  // Aborts a running exploration (reason given), ends its run in the store, stops the devices.
  void stop(const std::string& reason);

  // palpad --replay: starts the recorded run as the capture's run note says, before the replay's
  // first record (call it after start(), before the loop runs); `respond` gets the run's result.
  void replay_run(const RunNote& note, Responder respond);

  // fri::ExplorerHook: the cycle.
  std::optional<fri::JointArray> on_cycle(const fri::RobotState& state) noexcept override;
  // explorer::GripperPort (called from the cycle).
  void command(const explorer::GripperCommand& command) noexcept override;
  // explorer::RunSink (called from the cycle).
  void sample(const estimation::Sample& sample) noexcept override;
  void event(const estimation::Event& event) noexcept override;
  void progress(const explorer::Progress& progress) noexcept override;
  void phase_ended(estimation::Phase phase) noexcept override;
  void finished(const explorer::RunOutcome& outcome) noexcept override;

 private:
  struct WakeHandler {
    ExplorationService* self;
    using allocator_type = fri::HandlerAllocator<WakeHandler>;
    allocator_type get_allocator() const noexcept { return allocator_type(self->wake_memory_); }
    void operator()() const { self->on_wake(); }
  };
  struct PhaseNote {
    estimation::EventKind kind = estimation::EventKind::kPhaseStart;
    estimation::Phase phase = estimation::Phase::kContact;
    std::array<char, 160> reason{};  // abort events
  };

  void init(std::optional<transport::ReplaySet> replay);
  void register_methods();
  void wake() noexcept;
  void on_wake();
  void run_gripper_command(const explorer::GripperCommand& command);
  void hand_over_gripper_done(std::uint32_t id, bool ok, std::string_view message);
  void watch_stream();
  void start_run(const explorer::ExploreRequest& request, Responder respond);
  void begin_biasing(const explorer::ExploreRequest& request, Responder respond);
  void on_finger_sample();
  void begin_explorer();
  void cancel_biasing(const std::string& reason);
  // From `explore` to the run's end: waiting for the gripper, biasing, being created, running.
  bool busy_with_run() const;
  void wait_for_gripper(const explorer::ExploreRequest& request, Responder respond);
  void resume_waiting_start();  // on_wake: the waiting run starts once the gripper is done
  void cancel_waiting_start(const std::string& reason);
  void prepare_recorder();
  void on_run_begun(const Result<std::int64_t>& id);
  void end_run(explorer::RunStatus status, std::string reason);
  void estimate_in_background(std::int64_t run_id, bool final_estimate, store::RunStatus status,
                              std::optional<std::string> reason);
  void recognize_run(std::int64_t run_id, Responder respond);
  void publish(const std::string& method, const nlohmann::json& params);
  void acknowledge_gripper_fault(bool release, const CallContext& ctx, Responder respond);
  // N: above this grip force the gripper may hold an object (the open fingers measure < 0.1 N).
  static constexpr double kHeldForce = 1.0;
  nlohmann::json explorer_status() const;
  nlohmann::json progress_json() const;

  App& app_;
  Config config_;
  explorer::ExplorerOptions options_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<explorer::Explorer> explorer_;
  std::unique_ptr<Cell> cell_;
  // recognition.model, loaded at construction; used on the worker thread only.
  std::shared_ptr<const recognition::Recognizer> recognizer_;

  // The run in progress, owned by the io_context thread.
  std::optional<std::int64_t> run_id_;
  std::shared_ptr<capture::Recorder> recorder_;
  std::shared_ptr<capture::Recorder> spare_recorder_;  // opened ahead for the next run
  std::string recorder_error_;
  std::string capture_path_;
  std::vector<Responder> waiting_;  // `explore` calls answered when the run ends
  std::vector<std::weak_ptr<RpcPeer>> subscribers_;
  bool starting_ = false;           // the run is being created in the store
  // Between `explore` and the explorer's start: the fingertips re-estimate their bias.
  bool biasing_ = false;
  explorer::ExploreRequest biasing_request_;
  asio::steady_timer bias_timer_;
  // An `explore` that came while the gripper was carrying out a command (the previous run's end
  // opening it): started when the command completes, refused after kGripperWait.
  static constexpr std::chrono::seconds kGripperWait{15};
  bool start_waiting_ = false;
  explorer::ExploreRequest waiting_request_;
  std::optional<Responder> waiting_respond_;
  asio::steady_timer gripper_wait_timer_;
  bool ending_ = false;             // the run's end is being written
  std::uint64_t runs_started_ = 0;
  nlohmann::json last_result_;      // of the latest run, for `status`

  // Noted on the cycle, taken by on_wake().
  fri::HandlerMemory wake_memory_;
  bool wake_posted_ = false;
  std::array<explorer::GripperCommand, 8> gripper_queue_{};
  std::size_t gripper_queued_ = 0;
  std::size_t gripper_dropped_ = 0;
  std::array<PhaseNote, 16> phase_notes_{};
  std::size_t phase_noted_ = 0;
  bool progress_dirty_ = false;
  bool phase_end_pending_ = false;
  bool finished_pending_ = false;
  explorer::RunStatus finished_status_ = explorer::RunStatus::kCompleted;
  std::string finished_reason_;  // capacity reserved: assigned on the cycle without allocating
  std::uint64_t store_dropped_ = 0;
  std::optional<double> quality_low_since_;  // run clock since the FRI quality is below the minimum

  // Cycle bookkeeping.
  double clock_ = 0.0;  // s, the run clock: the sum of the FRI sample times
  std::array<std::uint64_t, 2> finger_seq_{};
  std::array<double, 2> finger_seen_{};  // run clock when the finger's latest sample was first seen
  int gripper_busy_ = 0;
  GripperCompletions gripper_completions_;  // answered commands, until the cycle that hands them over
  std::uint64_t cycles_ = 0;
  std::uint64_t cycles_at_last_watch_ = 0;
  bool stream_silent_ = false;  // the stream watch saw no monitoring message for fri.timeout_ms
  fri::SessionState session_state_ = fri::SessionState::kIdle;  // of the latest monitoring message
  asio::steady_timer stream_watch_;

  // Background work (estimation, finishing a run): one at a time, in order.
  std::deque<std::function<void()>> jobs_;
  std::thread worker_;
  std::mutex jobs_mutex_;
  std::condition_variable jobs_cv_;
  bool worker_stop_ = false;
  void post_job(std::function<void()> job);
  void worker_loop();
  // Runs `work` on the worker and answers with its result on the io thread.
  void answer_from_worker(Responder respond, std::function<RpcResult()> work);
};

}  // namespace palpa::daemon
