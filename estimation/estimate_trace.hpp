// The whole estimation of one trace: tare, crosstalk, pad model, stiffness, mass and COM, friction.
// What the daemon (after a run), `palpactl estimate` and the tests call.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "estimation/estimate.hpp"
#include "estimation/friction.hpp"
#include "estimation/mass_com.hpp"
#include "estimation/pad_model.hpp"
#include "estimation/settling.hpp"
#include "estimation/stiffness.hpp"
#include "estimation/trace.hpp"

namespace palpa::estimation {

struct EstimationOptions {
  Method method = Method::kPalpa;
  double contact_threshold = 0.10;  // N, the thesis's contact force
  SettlingOptions settling;
  MassComOptions mass_com;
  PadFitOptions pad;
  StiffnessOptions stiffness;
  FrictionOptions friction;
};

// Never fails as a whole: a quantity the trace cannot support is null with its reason in warnings.
Estimate estimate_trace(const Trace& trace, const std::string& name,
                        const EstimationOptions& options = {});

// The same estimation with what it was computed from: the sensor correction, the step and pose
// means the fits were made on, the fits themselves and the slide samples. estimate_trace returns
// its `estimate`; `palpactl report` plots the rest, so its plots show the result's own numbers.
struct TraceEstimation {
  Estimate estimate;
  SensorCorrection correction;
  std::optional<double> contact_width;  // detect_contact_width's (the thesis's contact)
  std::vector<StepMean> pad_steps;      // pad_calibration
  std::optional<PadFit> pad_fit;        // when the trace's own calibration gave the pad model
  std::vector<StepMean> squeeze_steps;
  std::vector<PoseMean> poses;  // rotate
  std::optional<MassComFit> mass_com;
  std::vector<SlideSample> slide;
};
TraceEstimation estimate_trace_detailed(const Trace& trace, const std::string& name,
                                        const EstimationOptions& options = {});

}  // namespace palpa::estimation
