// The finishing of a run on the worker (run_finisher.hpp).
#include "daemon/exploration/run_finisher.hpp"

#include <spdlog/spdlog.h>

#include "daemon/cell/run_note.hpp"
#include "daemon/exploration/run_result.hpp"
#include "daemon/explorer/run_estimate.hpp"
#include "daemon/recognition_model.hpp"
#include "estimation/estimate_json.hpp"
#include "estimation/recognition/recognition_json.hpp"

namespace palpa::daemon {

using nlohmann::json;

RunFinisher::RunFinisher(IoInbox& inbox, WorkerThread& worker, const Config& config,
                         const explorer::ExplorerOptions& options)
    : inbox_(inbox), worker_(worker), options_(options) {
  auto model = load_recognition_model(config.recognition);
  if (!model) {
    throw ConfigError(model.error().message);
  }
  recognizer_ = std::move(*model);
}

void RunFinisher::finish(Job job, store::Store& store, std::function<void(Outcome)> done) {
  worker_.post([this, job = std::move(job), store = &store, done = std::move(done)] {
    const std::int64_t run_id = job.run_id;
    store::RunStatus status = job.status;
    std::optional<std::string> reason = job.reason;
    estimation::Trace trace = job.view->build();
    apply_run_pad(job.pad, trace);
    estimation::TraceEstimation detailed = explorer::estimate_run_detailed(
        trace, options_, job.plan_warnings, "run " + std::to_string(run_id));
    estimation::Estimate& e = detailed.estimate;
    annotate_estimate(job.pad, e);
    // A pad calibration on an object that is not rigid (or without a pad fit) is refused: the run
    // ends aborted with the measured figure, before its result is recorded anywhere.
    std::optional<store::PadCalibration> calibration;
    if (job.final_estimate && job.pad_calibration && status == store::RunStatus::kFinished) {
      CalibrationVerdict verdict =
          judge_calibration(detailed, run_id, options_.estimation.stiffness.rigid_stiffness);
      calibration = std::move(verdict.record);
      if (verdict.refusal) {
        status = store::RunStatus::kAborted;
        reason = verdict.refusal;
        spdlog::warn("run {}: {}", run_id, *verdict.refusal);
      }
    }
    json estimate = estimation::to_json(e);
    annotate_estimate_json(job.pad, estimate);
    // Recognition of a finished run, with the same estimate; kept with it in the store. An
    // aborted run's estimate lacks what was not measured, so it is not recognised.
    std::optional<std::string> recognition;
    if (job.final_estimate && recognizer_ && status == store::RunStatus::kFinished) {
      auto r = recognition::recognize_estimate(*recognizer_, e);
      if (r) {
        recognition = recognition::to_json(*r, "run " + std::to_string(run_id)).dump();
        if (r->unknown) {
          spdlog::info("run {}: unknown object (nearest {}, d2 {:.1f} > {:.1f})", run_id,
                       r->nearest, r->distance2, r->bound2);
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
    if (job.recorder) {
      const json recorded = recorded_result(store::to_string(status), reason, job.label, estimate);
      std::string capture_note;
      if (auto s = job.recorder->close(); !s) {
        capture_note = "capture: " + s.error().message;
      } else if (auto a = append_recorded_result(job.recorder->path(), recorded); !a) {
        capture_note = "capture: " + a.error().message;
      }
      const auto st = job.recorder->stats();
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
    Outcome outcome;
    outcome.run_id = run_id;
    outcome.final_estimate = job.final_estimate;
    outcome.estimate = e;
    if (job.final_estimate) {
      outcome.stored = store->finish_run(run_id, status, reason, estimate.dump(), recognition);
      if (calibration && outcome.stored) {
        auto added = store->add_pad_calibration(*calibration);
        if (!added) {
          estimate["warnings"].push_back("store: the pad calibration was not stored: " +
                                         added.error().message);
        } else if (added->valid) {
          spdlog::info("run {}: pad calibration {} stored: k {:.4g} ± {:.2g}, n {:.3g}", run_id,
                       added->id, added->pad.k, added->pad.std.value_or(0.0), added->pad.n);
          outcome.calibration = std::move(*added);
        }
      }
      if (outcome.calibration) {
        estimate["pad_calibration"] = calibration_ref(outcome.calibration);
      }
      // The run as stored, read here rather than on the thread that answers FRI.
      auto info = store->get_run(run_id);
      if (info) {
        outcome.result = run_result_json(*info, estimate);
      } else {
        outcome.result = estimate;
        outcome.result["run_id"] = run_id;
        outcome.result["recognition"] =
            recognition ? json::parse(*recognition, nullptr, false) : json(nullptr);
      }
    }
    inbox_.post([done, outcome = std::move(outcome)]() mutable { done(std::move(outcome)); });
  });
}

void RunFinisher::recognize_stored(store::Store& store, std::int64_t run_id,
                                   const Responder& respond) {
  if (!recognizer_) {
    respond(fail(operation_failed("recognize: no model configured (recognition.model)")));
    return;
  }
  // All of it on the worker, where the model is used after each run: the store read too, which
  // may wait for an export's read transaction (issue 16); the answer comes back on the io thread.
  worker_.post([this, &store, run_id, respond] {
    const std::string what = "recognize: run " + std::to_string(run_id) + ": ";
    RpcResult answer = [&]() -> RpcResult {
      auto info = store.get_run(run_id);
      if (!info) {
        return fail(operation_failed(what + info.error().message));
      }
      if (!info->estimate_json) {
        return fail(operation_failed(what + "no estimate (the run made none)"));
      }
      auto estimate =
          estimation::estimate_from_json(json::parse(*info->estimate_json, nullptr, false));
      if (!estimate) {
        return fail(
            operation_failed(what + "stored estimate unreadable: " + estimate.error().message));
      }
      auto r = recognition::recognize_estimate(*recognizer_, *estimate);
      if (!r) {
        return fail(operation_failed(what + r.error().message));
      }
      json j = recognition::to_json(*r, "run " + std::to_string(run_id));
      j["run_id"] = run_id;
      return j;
    }();
    inbox_.post([respond, answer = std::move(answer)]() mutable { respond(std::move(answer)); });
  });
}

}  // namespace palpa::daemon
