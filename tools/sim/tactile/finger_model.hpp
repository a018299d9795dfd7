// The simulated finger's forward model: true wrench → 25 taxel counts, consistent with the linear
// calibration C shipped for it (config/fingers/): V = pinv(C) · w' + rest, then 12-bit
// quantisation, where w' is the true wrench plus the effects of physics.md §2 (noise, constant
// offset, normal-to- shear crosstalk, slow drift; sizes from catalog.yaml `sensor:`). A session
// de-biasing in free air and applying C recovers w' to within the quantisation.
#pragma once

#include "drivers/tactile/linear_calibration.hpp"
#include "drivers/tactile/types.hpp"
#include "palpa/result.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <random>
#include <string>

namespace palpa::sim::tactile {

using palpa::tactile::Counts;
using palpa::tactile::LinearMatrix;
using palpa::tactile::Volts;
using palpa::tactile::Wrench;

// physics.md §2, figures from catalog.yaml `sensor:`.
struct SensorEffects {
  double noise_force = 0.03;     // N, 1 σ per sample and axis
  double noise_moment = 0.0005;  // N·m
  double bias_force = 0.3;       // N, bound of the constant per-axis offset
  double bias_moment = 0.003;    // N·m
  double crosstalk = 0.03;       // share of Fz leaking into Fx and Fy
  double drift_force = 0.01;     // N per minute, random walk (1 σ after one minute)

  static SensorEffects none() { return {0, 0, 0, 0, 0, 0}; }
};

using Response = Eigen::Matrix<double, static_cast<int>(palpa::tactile::kTaxelCount), 6>;

class FingerModel {
 public:
  // Fails if C does not have rank 6 (no consistent forward model exists then).
  static Result<FingerModel> create(const LinearMatrix& calibration, SensorEffects effects,
                                    std::uint64_t seed);
  // From a linear calibration file (config/fingers/<finger>/K_<code>.txt).
  static Result<FingerModel> from_file(const std::string& path, SensorEffects effects,
                                       std::uint64_t seed);

  // Counts for the true wrench at simulated time t (s; non-decreasing between calls, for the
  // drift).
  Counts counts_for(const Wrench& wrench, double t);
  // Same, without noise, offset, crosstalk or drift: what an ideal finger would read.
  Counts ideal_counts_for(const Wrench& wrench) const;

  const Response& response() const noexcept { return response_; }  // pinv(C), V per N / N·m
  const Volts& rest_volts() const noexcept { return rest_; }       // unloaded taxel voltages
  const Wrench& offset() const noexcept { return offset_; }        // the constant offset drawn
  const Wrench& drift() const noexcept { return drift_; }          // the drift so far

 private:
  FingerModel(const Response& response, SensorEffects effects, std::uint64_t seed);
  Counts quantise(const Volts& volts) const;

  Response response_;
  SensorEffects effects_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Volts rest_;
  Wrench offset_ = Wrench::Zero();
  Wrench drift_ = Wrench::Zero();
  double crosstalk_x_ = 0.0;
  double crosstalk_y_ = 0.0;
  double last_t_ = 0.0;
};

}  // namespace palpa::sim::tactile
