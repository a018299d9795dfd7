// The whole estimation of one trace: tare, crosstalk, pad model, stiffness, mass and COM, friction.
// What the daemon (after a run), `palpactl estimate` and the tests call.
#pragma once

#include <string>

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

}  // namespace palpa::estimation
