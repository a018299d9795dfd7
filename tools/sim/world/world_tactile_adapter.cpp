#include "tools/sim/world/world_tactile_adapter.hpp"

#include <string>

namespace palpa::sim {

Result<tactile::LinearMatrix> linearise(const palpa::tactile::Calibration& calibration) {
  // The network's input scaling (map-min-max) is affine, so finite differences of a tenth of a
  // volt recover a linear network exactly up to rounding.
  constexpr double kStep = 0.1;
  const palpa::tactile::Volts zero = palpa::tactile::Volts::Zero();
  palpa::tactile::Wrench at_zero;
  calibration.evaluate(zero, at_zero);
  if (!at_zero.allFinite()) {
    return fail("calibration: not finite at zero volts");
  }
  tactile::LinearMatrix c;
  for (Eigen::Index k = 0; k < zero.size(); ++k) {
    palpa::tactile::Volts v = zero;
    v(k) = kStep;
    palpa::tactile::Wrench w;
    calibration.evaluate(v, w);
    if (!w.allFinite()) {
      return fail("calibration: not finite at taxel " + std::to_string(k) + " = " +
                  std::to_string(kStep) + " V");
    }
    c.col(k) = (w - at_zero) / kStep;
  }
  return c;
}

Result<tactile::FingerModel> forward_model_for(const palpa::tactile::Calibration& calibration,
                                               std::uint64_t seed) {
  auto c = linearise(calibration);
  if (!c) {
    return fail(c.error());
  }
  return tactile::FingerModel::create(*c, tactile::SensorEffects::none(), seed);
}

}  // namespace palpa::sim
