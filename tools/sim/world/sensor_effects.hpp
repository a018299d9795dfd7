// What a real fingertip sensor adds to the true wrench (physics.md §2), per finger: white noise, a
// constant offset, normal-to-shear crosstalk and a slow random walk of the force offset. Everything
// is drawn from the world's seed. Quantisation of the 25 taxel voltages is not here: the tactile
// emulator's forward model applies it when it turns this wrench into ADC counts.
#pragma once

#include <Eigen/Core>

#include <array>
#include <random>

#include "tools/sim/world/catalog.hpp"

namespace palpa::sim {

using Wrench = Eigen::Matrix<double, 6, 1>;  // [Fx, Fy, Fz, Mx, My, Mz], sensor frame

// One finger's drawn parameters (the "sensors" member of a truth file).
struct SensorParams {
  double noise_force = 0.0;   // N, σ per frame and axis
  double noise_moment = 0.0;  // N·m
  Wrench bias = Wrench::Zero();
  Eigen::Vector2d crosstalk_xy = Eigen::Vector2d::Zero();  // Fx += cx·Fz, Fy += cy·Fz
  double drift_per_sqrt_min = 0.0;                         // N/√min per force axis
};

// Draws a finger's parameters around the catalog figures: noise and drift within ±15 % and ±50 % of
// the catalog value, offsets uniform within the catalog bound, crosstalk of random sign with a
// magnitude between half the bound and the bound (the 1–5 % of physics.md §2 for the catalog's 3
// %).
SensorParams draw_sensor_params(const SensorSpec& spec, std::mt19937_64& rng);

class SensorEffects {
 public:
  SensorEffects(const SensorParams& params, std::uint64_t seed);

  // A new sensor frame `dt` after the previous one: advances the drift and draws this frame's
  // noise.
  Wrench frame(const Wrench& truth, double dt);

  const SensorParams& params() const { return params_; }
  // The offset as it is now (constant bias plus the drift so far), for truth and tests.
  Wrench offset() const;

 private:
  SensorParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d drift_ = Eigen::Vector3d::Zero();
};

}  // namespace palpa::sim
