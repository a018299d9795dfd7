#include "estimation/estimate_trace.hpp"

#include <algorithm>

namespace palpa::estimation {
namespace {

bool has_phase(const Trace& trace, Phase phase) {
  return std::any_of(trace.samples.begin(), trace.samples.end(),
                     [phase](const Sample& s) { return s.phase == phase; });
}

}  // namespace

Estimate estimate_trace(const Trace& trace, const std::string& name,
                        const EstimationOptions& options) {
  return estimate_trace_detailed(trace, name, options).estimate;
}

TraceEstimation estimate_trace_detailed(const Trace& trace, const std::string& name,
                                        const EstimationOptions& options) {
  TraceEstimation out;
  Estimate& e = out.estimate;
  e.trace = name;
  e.label = trace.header.label;
  e.method = options.method;
  const bool palpa = options.method == Method::kPalpa;

  SensorCorrection correction;
  if (auto tare = free_air_tare(trace)) {
    correction = *tare;
  } else {
    e.warnings.push_back(tare.error().message + "; the raw sensor offsets stay in every estimate");
  }
  if (palpa && !calibrate_crosstalk(trace, correction)) {
    e.warnings.push_back(
        "no squeeze or pad_calibration phase with enough normal force: Fz crosstalk not "
        "calibrated");
  }
  const int contact_samples = palpa ? 2 : 1;
  const auto contact =
      detect_contact_width(trace, correction, options.contact_threshold, contact_samples);
  out.contact_width = contact;

  // Pad model: the trace's own calibration where it has one, else the header's.
  std::optional<PadEstimate> pad;
  if (has_phase(trace, Phase::kPadCalibration)) {
    out.pad_steps = step_means(trace, Phase::kPadCalibration, correction, options.settling);
    if (auto fit = fit_pad_model(out.pad_steps, options.method, contact, options.pad)) {
      pad = fit->pad;
      out.pad_fit = *fit;
    } else {
      e.warnings.push_back(fit.error().message);
    }
  }
  if (!pad && trace.header.pad) {
    pad = trace.header.pad;
  }
  e.pad = pad;
  if (!pad) {
    e.warnings.push_back("no pad model (no pad_calibration phase, none in the header)");
  }

  if (has_phase(trace, Phase::kSqueeze)) {
    if (!pad) {
      e.warnings.push_back("stiffness: no pad model to subtract");
    } else {
      out.squeeze_steps = step_means(trace, Phase::kSqueeze, correction, options.settling);
      if (auto fit =
              fit_stiffness(out.squeeze_steps, *pad, options.method, contact, options.stiffness)) {
        e.stiffness = fit->estimate;
      } else {
        e.warnings.push_back(fit.error().message);
      }
    }
  } else if (has_phase(trace, Phase::kPadCalibration)) {
    // The pad calibration is made on a rigid body by definition (physics.md §3.2).
    e.stiffness = StiffnessEstimate{};
  } else {
    e.warnings.push_back("stiffness: no squeeze phase");
  }

  if (has_phase(trace, Phase::kRotate)) {
    auto poses = rotate_pose_means(trace, correction, options.settling);
    if (poses) {
      out.poses = *poses;
    }
    if (!poses) {
      e.warnings.push_back(poses.error().message);
    } else if (auto fit = fit_mass_com(*poses, options.method, options.mass_com)) {
      out.mass_com = *fit;
      e.mass = MassEstimate{fit->mass, fit->mass_std};
      ComEstimate com;
      for (std::size_t i = 0; i < 3; ++i) {
        const auto k = static_cast<Eigen::Index>(i);
        com.std[i] = fit->com_std(k);
        com.observable[i] = fit->observable[i];
        if (fit->observable[i]) {
          com.value[i] = fit->com(k);
        } else {
          e.warnings.push_back(std::string("com ") + "xyz"[i] +
                               ": not observable from these poses (std " +
                               std::to_string(fit->com_std(k) * 1e3) + " mm above the bound of " +
                               std::to_string(options.mass_com.com_std_bound * 1e3) + " mm)");
        }
      }
      e.com = com;
      e.condition_number = fit->condition_number;
      if (fit->mass <= 0.0) {
        e.warnings.push_back("mass: not positive; check the sign of gravity and the sensor wrench");
      }
    } else {
      e.warnings.push_back(fit.error().message);
    }
  } else {
    e.warnings.push_back("mass, com: no rotate phase");
  }

  if (has_phase(trace, Phase::kSlide)) {
    out.slide = slide_samples(trace, correction, options.friction);
    if (auto friction = estimate_friction(out.slide, options.method, options.friction)) {
      e.friction = *friction;
      if (!palpa) {
        e.warnings.push_back("thesis method: μ_k and σ are not estimated");
      }
    } else {
      e.warnings.push_back(friction.error().message);
    }
  } else {
    e.warnings.push_back("friction: no slide phase");
  }
  out.correction = correction;
  return out;
}

}  // namespace palpa::estimation
