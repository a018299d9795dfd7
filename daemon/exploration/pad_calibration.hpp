// The pad calibration as a workflow (issue 17): which pad model a run uses, what it says about it,
// and what a `calibrate_pad` run leaves in the store.
//
// A run of the pad_calibration phase alone (`calibrate_pad`, `palpactl calibrate pads`) fits the
// pad model on a rigid object (physics.md §3.2) and, when it finished on an object judged rigid
// from its own steps (estimation::series_compliance), adds a valid store::PadCalibration; a
// compliant object ends the run aborted with the measured figure as its reason (the record is kept,
// invalid). Every later run without its own pad_calibration phase takes the newest valid
// calibration as its trace header's pad, with its spread; without one, the configured
// explorer.pad_k with explorer.pad_k_rel_std, and a warning. The run's estimate names the
// calibration it used ("pad_calibration"), and the capture's run note carries the pad, so that
// `palpad --replay` estimates with the same pad whatever its store holds.
//
// Pure functions, no I/O: the run controller calls them on the io thread, the run finisher on the
// worker.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "estimation/estimate.hpp"
#include "estimation/estimate_trace.hpp"
#include "estimation/trace.hpp"
#include "store/store.hpp"

namespace palpa::daemon {

// The pad a run estimates with.
struct RunPad {
  // The run has its own pad_calibration phase: its fit is the pad, nothing below applies.
  bool own_calibration = false;
  // Recorded before palpad knew pad calibrations (a replay of an older capture): the header pad as
  // the configuration gives it, no spread, no warning, no "pad_calibration" member, as then.
  bool legacy = false;
  std::optional<estimation::PadEstimate> pad;  // the trace header's pad, with its std
  // The stored calibration it is (null: the configured explorer.pad_k).
  std::optional<store::PadCalibration> calibration;
  std::optional<std::string> warning;  // "no pad calibration: ..." when there is none
};

// A run of these phases (empty: the configured ones) is a pad calibration when it is the
// pad_calibration phase alone.
bool is_pad_calibration_run(const std::vector<estimation::Phase>& phases);

// The pad of a run of `phases`: `calibration` when there is one, else explorer.pad_k ±
// pad_k_rel_std.
RunPad run_pad(const std::vector<estimation::Phase>& phases, const ExplorerConfig& config,
               const std::optional<store::PadCalibration>& calibration);

// The run note's "pad" member (run_note.hpp) and back; a note without one (null) is a legacy run.
nlohmann::json to_note_json(const RunPad& pad);
Result<RunPad> run_pad_from_note(const nlohmann::json& note_pad, const ExplorerConfig& config);

// {"id", "run_id", "date"} of a calibration, null for none: the run's "pad_calibration" member.
nlohmann::json calibration_ref(const std::optional<store::PadCalibration>& calibration);

// What estimation adds to a run: the header pad set on the trace, and after the estimate the
// warning and the "pad_calibration" member of its JSON.
void apply_run_pad(const RunPad& pad, estimation::Trace& trace);
void annotate_estimate(const RunPad& pad, estimation::Estimate& estimate);
void annotate_estimate_json(const RunPad& pad, nlohmann::json& estimate);

// A calibration run's outcome, judged from its estimation: a valid record (a pad fit on an object
// judged rigid), an invalid one with the reason naming the measured figure (not rigid), or no
// record when no pad model was fitted; `refusal` is then the run's abort reason.
// `rigid_stiffness` is the stiffness estimator's threshold (StiffnessOptions::rigid_stiffness):
// the same fact decides what is rigid.
struct CalibrationVerdict {
  std::optional<store::PadCalibration> record;  // to store (valid, or refused for the record)
  std::optional<std::string> refusal;
};
CalibrationVerdict judge_calibration(const estimation::TraceEstimation& estimation,
                                     std::int64_t run_id, double rigid_stiffness);

// `status`'s "pad_calibration" section: the calibration in use and its age at `now`, or
// {"in_use": null, ...} naming the configured pad.
nlohmann::json calibration_status(const std::optional<store::PadCalibration>& calibration,
                                  const ExplorerConfig& config,
                                  std::chrono::system_clock::time_point now);

// Seconds from an ISO 8601 UTC date of the store ("2026-12-24T10:31:02.123Z") to `now`; nullopt
// for a text of another shape.
std::optional<double> age_seconds(const std::string& date,
                                  std::chrono::system_clock::time_point now);

}  // namespace palpa::daemon
