// The pad calibration as a workflow (pad_calibration.hpp).
#include "daemon/exploration/pad_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "estimation/pad_model.hpp"

namespace palpa::daemon {

using estimation::PadEstimate;
using estimation::Phase;
using nlohmann::json;

namespace {

// Three significant digits: a measured figure in a reason or a warning.
std::string figure(double value) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3g", value);
  return buf;
}

json pad_json(const PadEstimate& p) {
  return {{"model", p.model},
          {"k", p.k},
          {"n", p.n},
          {"std", p.std ? json(*p.std) : json(nullptr)},
          {"n_std", p.n_std ? json(*p.n_std) : json(nullptr)}};
}

std::optional<double> optional_number(const json& j, const char* key) {
  if (j.contains(key) && j[key].is_number()) {
    return j[key].get<double>();
  }
  return std::nullopt;
}

// The configured pad (explorer.pad_k, pad_n) without a spread: what the explorer writes into the
// trace header (options_from_config.cpp) and what a legacy run used.
std::optional<PadEstimate> configured_pad(const ExplorerConfig& config) {
  if (!config.pad_k) {
    return std::nullopt;
  }
  PadEstimate pad;
  pad.model = config.pad_n == 2.0 ? "quadratic" : "power";
  pad.k = *config.pad_k;
  pad.n = config.pad_n;
  return pad;
}

}  // namespace

bool is_pad_calibration_run(const std::vector<Phase>& phases) {
  return phases.size() == 1 && phases.front() == Phase::kPadCalibration;
}

RunPad run_pad(const std::vector<Phase>& phases, const ExplorerConfig& config,
               const std::optional<store::PadCalibration>& calibration) {
  const std::vector<Phase>& run_phases = phases.empty() ? config.phases : phases;
  RunPad out;
  if (std::find(run_phases.begin(), run_phases.end(), Phase::kPadCalibration) != run_phases.end()) {
    out.own_calibration = true;
    return out;
  }
  if (calibration) {
    out.pad = calibration->pad;
    out.calibration = calibration;
    return out;
  }
  out.pad = configured_pad(config);
  if (out.pad) {
    // The configured pad's uncertainty reaches the stiffness spread through its std
    // (estimation/stiffness.cpp: the pad's relative std scales the refit with k_pad moved).
    out.pad->std = config.pad_k_rel_std * out.pad->k;
    out.warning = "no pad calibration: stiffness uses the configured explorer.pad_k (±" +
                  figure(100.0 * config.pad_k_rel_std) +
                  " %); palpactl calibrate pads measures the pads";
  } else {
    out.warning =
        "no pad calibration and no explorer.pad_k: palpactl calibrate pads measures the pads";
  }
  return out;
}

json to_note_json(const RunPad& pad) {
  if (pad.legacy) {
    return nullptr;
  }
  json j = {{"own_calibration", pad.own_calibration},
            {"pad", pad.pad ? pad_json(*pad.pad) : json(nullptr)},
            {"calibration", calibration_ref(pad.calibration)},
            {"warning", pad.warning ? json(*pad.warning) : json(nullptr)}};
  return j;
}

Result<RunPad> run_pad_from_note(const json& note_pad, const ExplorerConfig& config) {
  RunPad out;
  if (note_pad.is_null()) {
    out.legacy = true;
    out.pad = configured_pad(config);
    return out;
  }
  if (!note_pad.is_object()) {
    return fail("pad: not an object");
  }
  out.own_calibration = note_pad.value("own_calibration", false);
  if (const json& p = note_pad.value("pad", json()); p.is_object()) {
    PadEstimate pad;
    const auto k = optional_number(p, "k");
    const auto n = optional_number(p, "n");
    if (!p.contains("model") || !p["model"].is_string() || !k || !n || !(*k > 0.0) || !(*n > 0.0)) {
      return fail("pad.pad: needs model, k > 0 and n > 0");
    }
    pad.model = p["model"].get<std::string>();
    pad.k = *k;
    pad.n = *n;
    pad.std = optional_number(p, "std");
    pad.n_std = optional_number(p, "n_std");
    out.pad = pad;
  }
  if (const json& c = note_pad.value("calibration", json()); c.is_object()) {
    store::PadCalibration calibration;
    calibration.id = c.value("id", std::int64_t{0});
    if (c.contains("run_id") && c["run_id"].is_number_integer()) {
      calibration.run_id = c["run_id"].get<std::int64_t>();
    }
    calibration.created = c.value("date", std::string());
    if (out.pad) {
      calibration.pad = *out.pad;
    }
    out.calibration = calibration;
  }
  if (const json& w = note_pad.value("warning", json()); w.is_string()) {
    out.warning = w.get<std::string>();
  }
  return out;
}

json calibration_ref(const std::optional<store::PadCalibration>& calibration) {
  if (!calibration) {
    return nullptr;
  }
  return {{"id", calibration->id},
          {"run_id", calibration->run_id ? json(*calibration->run_id) : json(nullptr)},
          {"date", calibration->created}};
}

void apply_run_pad(const RunPad& pad, estimation::Trace& trace) {
  if (!pad.own_calibration) {
    trace.header.pad = pad.pad;
  }
}

void annotate_estimate(const RunPad& pad, estimation::Estimate& estimate) {
  if (pad.warning && !pad.legacy) {
    estimate.warnings.push_back(*pad.warning);
  }
}

void annotate_estimate_json(const RunPad& pad, json& estimate) {
  if (!pad.legacy && !pad.own_calibration) {
    estimate["pad_calibration"] = calibration_ref(pad.calibration);
  }
}

CalibrationVerdict judge_calibration(const estimation::TraceEstimation& estimation,
                                     std::int64_t run_id, double rigid_stiffness) {
  CalibrationVerdict out;
  if (!estimation.pad_fit) {
    std::string why;
    for (const auto& w : estimation.estimate.warnings) {
      if (w.rfind("pad_calibration", 0) == 0) {
        why += (why.empty() ? "" : "; ") + w;
      }
    }
    out.refusal = "pad calibration failed: no pad model was fitted" +
                  (why.empty() ? std::string() : " (" + why + ")");
    return out;
  }
  const estimation::PadFit& fit = *estimation.pad_fit;
  store::PadCalibration c;
  c.run_id = run_id;
  c.pad = fit.pad;
  c.contact_width = fit.contact_width;
  c.chi2_per_dof = fit.chi2_per_dof;
  if (!fit.series) {
    c.reason =
        "pad calibration refused: fewer than 4 steps in contact to judge the object's "
        "rigidity";
  } else if (const estimation::SeriesCompliance& s = *fit.series;
             s.compliance * rigid_stiffness > 1.0) {
    // Rigid: whatever the closing took up beyond the pads is what an object stiffer than the
    // stiffness estimator's rigid threshold would take up (physics.md §3.2, §3.3).
    c.reason = "pad calibration refused: the object is not rigid: beyond the pads it took up " +
               figure(s.compression * 1e3) + " mm of the " + figure(s.closure * 1e3) +
               " mm closing at " + figure(s.force) + " N (a stiffness of " +
               figure(1.0 / s.compliance) + " N/m; a rigid object is stiffer than " +
               figure(rigid_stiffness) + " N/m): calibrate on a rigid object";
  }
  c.valid = !c.reason;
  out.refusal = c.reason;
  out.record = std::move(c);
  return out;
}

std::optional<double> age_seconds(const std::string& date,
                                  std::chrono::system_clock::time_point now) {
  std::tm tm{};
  int ms = 0;
  if (std::sscanf(date.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3dZ", &tm.tm_year, &tm.tm_mon,
                  &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms) != 7) {
    return std::nullopt;
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  const std::time_t t = timegm(&tm);
  if (t == static_cast<std::time_t>(-1)) {
    return std::nullopt;
  }
  const double then = static_cast<double>(t) + ms * 1e-3;
  const double at =
      std::chrono::duration<double>(now.time_since_epoch()).count();  // the system clock's epoch
  return at - then;
}

json calibration_status(const std::optional<store::PadCalibration>& calibration,
                        const ExplorerConfig& config, std::chrono::system_clock::time_point now) {
  json configured = {{"k", config.pad_k ? json(*config.pad_k) : json(nullptr)},
                     {"n", config.pad_n},
                     {"rel_std", config.pad_k_rel_std}};
  if (!calibration) {
    return {{"in_use", nullptr}, {"configured", configured}};
  }
  json in_use = calibration_ref(calibration);
  const auto age = age_seconds(calibration->created, now);
  in_use["age_s"] = age ? json(std::round(*age)) : json(nullptr);
  in_use["pad"] = pad_json(calibration->pad);
  return {{"in_use", in_use}, {"configured", configured}};
}

}  // namespace palpa::daemon
