// Object stiffness from closing steps (physics.md §3.3, phase `squeeze`).
//
// Both variants subtract the pads' share of the closing displacement (pad model of §3.2).
// thesis: contact at the single-sample 0.10 N crossing, f = k·δ through the origin.
// palpa: contact width free, f = k·δ and f = k·δⁿ fitted with the pads' share of every step's
// uncertainty (effective variance), the power law kept only where its residual is significantly
// lower (F-test), a rigid object recognised by its stiffness exceeding the pads' by far.
#pragma once

#include <optional>
#include <vector>

#include "estimation/estimate.hpp"
#include "estimation/pad_model.hpp"
#include "palpa/result.hpp"

namespace palpa::estimation {

struct StiffnessOptions {
  double min_force = 0.05;         // N: steps below are taken as not yet in contact
  double rigid_stiffness = 1e5;    // N/m: a stiffer object (secant at the largest force) is rigid
  double power_f_threshold = 15.0;  // F statistic above which the power law is the better model
};

struct StiffnessFit {
  StiffnessEstimate estimate;
  double rss_linear = 0.0;  // whitened residual sums of squares
  std::optional<double> rss_power;
};

Result<StiffnessFit> fit_stiffness(const std::vector<StepMean>& steps, const PadEstimate& pad,
                                   Method method, std::optional<double> thesis_contact_width,
                                   const StiffnessOptions& options = {});

// Secant stiffness f / δ(f) of an estimate at force f; nullopt for a rigid object.
std::optional<double> secant_stiffness(const StiffnessEstimate& estimate, double force);

}  // namespace palpa::estimation
