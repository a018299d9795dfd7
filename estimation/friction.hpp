// Friction from the `slide` phase (physics.md §3.4).
//
// thesis: F_t/F_n a while after the stop, reported as μ_s (by the model that reading is μ_k).
// palpa: μ_s from the break-away of the slowest speed (the change point of the ratio from the stick
// ramp to the slip, the ramp's fit extrapolated over the sampling interval); μ_k from the post-stop
// plateaus; σ from the sliding level above the plateau at each speed. Spreads: the samples' scatter
// plus the sensors' offset drift.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "estimation/estimate.hpp"
#include "estimation/frames.hpp"
#include "estimation/trace.hpp"
#include "palpa/result.hpp"

namespace palpa::estimation {

// One slide sample, reduced to the pair: tangential force on the fingers in the grasp x–y plane,
// total normal force of both fingers, the fingers' velocity relative to the object.
struct SlideSample {
  double t = 0.0;
  int step = 0;
  Eigen::Vector2d tangential = Eigen::Vector2d::Zero();  // N, sum of both fingers, grasp frame
  double normal = 0.0;                                   // N, sum of both fingers
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();    // m/s
  bool after_stop = false;  // after this step's `stop` event (or its motion's end)
};

struct FrictionOptions {
  double moving_speed = 1e-5;  // m/s: slower is standing still
  double ramp_low = 0.3;       // stick-ramp samples used: ratio above this share of the peak
  double breakaway_drop =
      0.05;  // a fall of the ratio by this much (or 8 noise stds) ends the break-away search
  // Break-away (change point of the ratio from stick to slip): samples after the first drop in
  // the slip segment, and the noise stds by which the first slip sample must lie below the
  // stick ramp's continuation.
  std::size_t slip_samples = 10;
  double breakaway_significance = 5.0;
  // A stick ramp that is not straight (F test) is fitted by a parabola above this share of its
  // peak only.
  double curved_ramp_low = 0.8;
  double plateau_skip = 0.2;      // s after the stop before the plateau is averaged
  double slide_skip = 0.2;        // s after break-away before the sliding level is averaged
  double thesis_delay = 0.5;      // s after the stop where the thesis reads its coefficient
  double min_normal_force = 0.2;  // N: a lighter grip gives no friction estimate
  // N per √minute, per finger and axis: the random walk of the sensor offsets (physics.md §2,
  // "slow drift"). The normal force keeps the free-air tare of the trace's start (t = 0), the
  // shear is re-tared on the still hold before the motion; the offsets' walk since then is part
  // of every spread. 0 for a sensor that does not drift.
  double drift_force = 0.01;
  // The rate above is a sensor type's figure; one sensor's own rate is within ±this share of it
  // (catalog.yaml's sensors are drawn at 0.5–1.5× theirs, tools/sim/world/sensor_effects.cpp) and
  // unknown: a walk at a rate uniform in that range has the mean variance of the nominal's times
  // 1 + spread²/3.
  double drift_rate_spread = 0.5;
};

// The slide phase of a trace as SlideSamples (corrected by `correction`); `after_stop` from the
// `stop` events, or where there are none, from the step's last moving sample.
std::vector<SlideSample> slide_samples(const Trace& trace, const SensorCorrection& correction,
                                       const FrictionOptions& options = {});

// μ_s is null where no step shows a break-away (the ratio never falls from a stick ramp to a
// sliding level, or the ramp is too short to fit): the reasons go to `warnings` where given.
Result<FrictionEstimate> estimate_friction(const std::vector<SlideSample>& samples, Method method,
                                           const FrictionOptions& options = {},
                                           std::vector<std::string>* warnings = nullptr);

}  // namespace palpa::estimation
