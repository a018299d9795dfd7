#include "tools/sim/world/sensor_effects.hpp"

#include <cmath>

namespace palpa::sim {

SensorParams draw_sensor_params(const SensorSpec& spec, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> around(0.85, 1.15);
  std::uniform_real_distribution<double> drift(0.5, 1.5);
  std::uniform_real_distribution<double> magnitude(0.5, 1.0);
  SensorParams p;
  p.noise_force = spec.noise_force * around(rng);
  p.noise_moment = spec.noise_moment * around(rng);
  for (int i = 0; i < 3; ++i) {
    p.bias(i) = spec.bias_force * unit(rng);
  }
  for (int i = 3; i < 6; ++i) {
    p.bias(i) = spec.bias_moment * unit(rng);
  }
  for (int i = 0; i < 2; ++i) {
    const double sign = unit(rng) < 0.0 ? -1.0 : 1.0;
    p.crosstalk_xy(i) = sign * spec.crosstalk * magnitude(rng);
  }
  p.drift_per_sqrt_min = spec.drift_force * drift(rng);
  return p;
}

SensorEffects::SensorEffects(const SensorParams& params, std::uint64_t seed)
    : params_(params), rng_(seed) {}

Wrench SensorEffects::offset() const {
  Wrench o = params_.bias;
  o.head<3>() += drift_;
  return o;
}

Wrench SensorEffects::frame(const Wrench& truth, double dt) {
  // Random walk: variance grows by drift² per minute.
  const double step = params_.drift_per_sqrt_min * std::sqrt(dt / 60.0);
  for (int i = 0; i < 3; ++i) {
    drift_(i) += step * normal_(rng_);
  }
  Wrench w = truth + offset();
  w(0) += params_.crosstalk_xy(0) * truth(2);
  w(1) += params_.crosstalk_xy(1) * truth(2);
  for (int i = 0; i < 3; ++i) {
    w(i) += params_.noise_force * normal_(rng_);
  }
  for (int i = 3; i < 6; ++i) {
    w(i) += params_.noise_moment * normal_(rng_);
  }
  return w;
}

}  // namespace palpa::sim
