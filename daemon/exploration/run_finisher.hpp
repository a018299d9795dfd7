// The finishing of a run, on the worker: the estimate of its completed part (at each phase end and
// at its end), the recognition of a finished run, the closing of its capture with the recorded
// result, and the run's end in the store; the outcome comes back to the io_context thread. The
// `recognize` method's recognition of a stored run runs here too: the model is used on the worker
// only, one recognition at a time.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "capture/recorder.hpp"
#include "config/config.hpp"
#include "daemon/exploration/pad_calibration.hpp"
#include "daemon/explorer/explorer.hpp"
#include "daemon/json_rpc.hpp"
#include "estimation/recognition/recognizer.hpp"
#include "palpa/io_inbox.hpp"
#include "palpa/worker_thread.hpp"
#include "store/store.hpp"

namespace palpa::daemon {

class RunFinisher {
 public:
  // What to estimate: the run's completed part, and at its end how it ended and its capture.
  struct Job {
    std::int64_t run_id = 0;
    bool final_estimate = false;  // the run's end: recognised (when finished), capture, store
    store::RunStatus status = store::RunStatus::kRunning;
    std::optional<std::string> reason;
    std::shared_ptr<explorer::Explorer::CompletedTraceView> view;
    std::shared_ptr<capture::Recorder> recorder;  // closed with the recorded result (may be null)
    std::optional<std::string> label;
    std::vector<std::string> plan_warnings;  // the explorer's, copied on the io thread
    RunPad pad;                              // the pad it estimates with (pad_calibration.hpp)
    // A run of the pad_calibration phase alone: at its end judged, and its calibration stored.
    bool pad_calibration = false;
  };
  // its implicit moves are noexcept; clang-tidy 14 reads the defaulted members as throwing.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  struct Outcome {
    std::int64_t run_id = 0;
    bool final_estimate = false;
    estimation::Estimate estimate;
    Status stored;          // the store's finish_run (final only)
    nlohmann::json result;  // the run result (final only)
    // A pad calibration run's valid calibration, as stored (final only).
    std::optional<store::PadCalibration> calibration;
  };

  // Loads recognition.model when configured; throws ConfigError when it does not load.
  RunFinisher(IoInbox& inbox, WorkerThread& worker, const Config& config,
              const explorer::ExplorerOptions& options);

  // Estimates (and at the run's end finishes) `job` on the worker; `done` gets the outcome on the
  // io_context thread. The view must stay valid until then.
  void finish(Job job, store::Store& store, std::function<void(Outcome)> done);
  // `recognize`: a stored run's estimate through the configured model; answered on the io thread.
  void recognize_stored(store::Store& store, std::int64_t run_id, const Responder& respond);

 private:
  IoInbox& inbox_;  // the worker's answers to the io thread
  WorkerThread& worker_;
  const explorer::ExplorerOptions& options_;
  // recognition.model, loaded at construction; used on the worker thread only.
  std::shared_ptr<const recognition::Recognizer> recognizer_;
};

}  // namespace palpa::daemon
