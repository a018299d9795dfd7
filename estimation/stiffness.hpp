// Object stiffness from closing steps (physics.md §3.3, phase `squeeze`).
//
// Both variants subtract the pads' share of the closing displacement (pad model of §3.2).
// thesis: contact at the single-sample 0.10 N crossing, f = k·δ through the origin.
// palpa: contact width free, f = k·δ and f = k·δⁿ fitted with the pads' share of every step's
// uncertainty (effective variance), the power law kept only where its residual is significantly
// lower (F-test), a rigid object recognised by its stiffness exceeding the pads' by far; the
// contact's creep and hysteresis, outside §3.3's elastic model, taken out of the step means first.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "estimation/estimate.hpp"
#include "estimation/pad_model.hpp"
#include "palpa/result.hpp"

namespace palpa::estimation {

struct StiffnessOptions {
  double min_force = 0.05;       // N: steps below are taken as not yet in contact
  double rigid_stiffness = 1e5;  // N/m: a stiffer object (secant at the largest force) is rigid
  // The power law replaces the line only where the F test (one parameter more) rejects the line at
  // this false-alarm probability: a linear object is then reported as a power law in 1 squeeze of
  // 10⁴, while a Hertzian one (n = 1.5) gives F in the thousands.
  double power_false_alarm = 1e-4;
  // Relative std of k_pad where the pad model carries none (the trace header's): its error
  // shifts every step's pad share alike and is added to the spread of k (and n).
  double pad_rel_std = 0.01;
  // The contact's creep and hysteresis (docs/sim.md "The realistic world": elastomer pads relax
  // by several per cent over tens of seconds; F/T sensors and pads show 0.5–2 % of full scale of
  // hysteresis). physics.md §3.3's stiffness is the elastic curve, the middle of the loop, but a
  // monotonic squeeze measures the loading branch, `contact_hysteresis` of the force above it
  // once `hysteresis_width` of closing has passed since contact (a Dahl element), and every hold
  // at constant width relaxes the force towards (1 − `contact_creep`) of it with `creep_time` (a
  // standard linear solid). One loading squeeze cannot tell either from the elastic curve: both
  // are taken out of the step means at these sizes before the fit (elastic_step_forces), and the
  // shift of (k, n) that made, within ±`contact_size_spread` of its size (uniformly), joins
  // the spread. 0 and 0: the step means are taken as elastic.
  double contact_hysteresis = 0.005;
  double hysteresis_width = 50e-6;  // m
  double contact_creep = 0.005;
  double creep_time = 3.0;  // s
  double contact_size_spread = 0.5;
};

// Options for a contact that follows §3.3's elastic model, with no hysteresis or creep to take
// out: physics.md's model world (the shared traces' simulator), synthetic steps.
inline StiffnessOptions elastic_contact() {
  StiffnessOptions o;
  o.contact_hysteresis = 0.0;
  o.contact_creep = 0.0;
  return o;
}

// Critical value of F(1, dof) at upper-tail probability `alpha`: the square of Student's t
// quantile (two-sided), from the normal quantile by the Cornish–Fisher expansion (within 2 % for
// dof ≥ 5 and alpha ≥ 1e-6).
double f_critical_one(double dof, double alpha);

struct StiffnessFit {
  StiffnessEstimate estimate;
  double rss_linear = 0.0;  // whitened residual sums of squares
  std::optional<double> rss_power;
  std::vector<std::string> warnings;  // a power-law fit that failed, a spread not propagated
};

// The squeeze's step means with the contact's hysteresis and creep (StiffnessOptions) taken out:
// each step's force as the elastic curve would have carried it, for an object first touched at
// gripper width `contact_width`. Steps without timing (all times 0) get no creep correction.
std::vector<StepMean> elastic_step_forces(const std::vector<StepMean>& steps, double contact_width,
                                          const StiffnessOptions& options);

Result<StiffnessFit> fit_stiffness(const std::vector<StepMean>& steps, const PadEstimate& pad,
                                   Method method, std::optional<double> thesis_contact_width,
                                   const StiffnessOptions& options = {});

// The object's own compression δ(f) = (f/k)^(1/n) at grip force f (the fitted curve of §3.3);
// nullopt for a rigid object.
std::optional<double> object_compression(const StiffnessEstimate& estimate, double force);

// Secant stiffness f / δ(f) of an estimate at force f; nullopt for a rigid object.
std::optional<double> secant_stiffness(const StiffnessEstimate& estimate, double force);

}  // namespace palpa::estimation
