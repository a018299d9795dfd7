#include "tools/sim/tactile/finger_model.hpp"

#include "drivers/tactile/calibration.hpp"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>

namespace palpa::sim::tactile {

Result<FingerModel> FingerModel::create(const LinearMatrix& calibration, SensorEffects effects,
                                        std::uint64_t seed) {
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(calibration);
  if (cod.rank() != 6) {
    return fail("finger model: calibration matrix has rank " + std::to_string(cod.rank()) +
                ", needs 6");
  }
  const Response response = cod.pseudoInverse();
  return FingerModel(response, effects, seed);
}

Result<FingerModel> FingerModel::from_file(const std::string& path, SensorEffects effects,
                                           std::uint64_t seed) {
  auto text = palpa::tactile::read_text_file(path);
  if (!text) {
    return fail(text.error());
  }
  auto calibration = palpa::tactile::LinearCalibration::parse(*text, path);
  if (!calibration) {
    return fail(calibration.error());
  }
  return create(calibration->matrix(), effects, seed);
}

FingerModel::FingerModel(const Response& response, SensorEffects effects, std::uint64_t seed)
    : response_(response), effects_(effects), rng_(seed) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  // Unloaded taxels sit mid-range with a spread, leaving room for the load in both directions.
  for (Eigen::Index k = 0; k < rest_.size(); ++k) {
    rest_(k) = 1.2 + 0.45 * (1.0 + unit(rng_));
  }
  for (int i = 0; i < 3; ++i) {
    offset_(i) = effects_.bias_force * unit(rng_);
    offset_(i + 3) = effects_.bias_moment * unit(rng_);
  }
  crosstalk_x_ = effects_.crosstalk * unit(rng_);
  crosstalk_y_ = effects_.crosstalk * unit(rng_);
}

Counts FingerModel::quantise(const Volts& volts) const {
  Counts counts{};
  for (std::size_t k = 0; k < counts.size(); ++k) {
    const double c =
        std::round(volts(static_cast<Eigen::Index>(k)) / palpa::tactile::kVoltsPerCount);
    counts[k] = static_cast<std::uint16_t>(std::clamp(c, 0.0, double{palpa::tactile::kMaxCount}));
  }
  return counts;
}

Counts FingerModel::ideal_counts_for(const Wrench& wrench) const {
  return quantise(rest_ + response_ * wrench);
}

Counts FingerModel::counts_for(const Wrench& wrench, double t) {
  const double dt = std::max(0.0, t - last_t_);
  last_t_ = std::max(last_t_, t);
  if (effects_.drift_force > 0.0 && dt > 0.0) {
    const double step = effects_.drift_force * std::sqrt(dt / 60.0);
    for (int i = 0; i < 3; ++i) {
      drift_(i) += step * normal_(rng_);
    }
  }
  Wrench w = wrench + offset_ + drift_;
  w(0) += crosstalk_x_ * wrench(2);
  w(1) += crosstalk_y_ * wrench(2);
  for (int i = 0; i < 3; ++i) {
    w(i) += effects_.noise_force * normal_(rng_);
    w(i + 3) += effects_.noise_moment * normal_(rng_);
  }
  return quantise(rest_ + response_ * w);
}

}  // namespace palpa::sim::tactile
