// The world behind the fingertip emulators: the emulator's clock is the world's clock and its
// wrench source is what the world's sensor reads (World::reading, with noise, offset, crosstalk and
// drift already in it, docs/sim.md), so the emulator's forward model adds only the 25-taxel
// quantisation (its own effects are switched off, SensorEffects::none()).
#pragma once

#include <cstdint>

#include "drivers/tactile/calibration.hpp"
#include "palpa/result.hpp"
#include "tools/sim/tactile/finger_model.hpp"
#include "tools/sim/tactile/sim_clock.hpp"
#include "tools/sim/tactile/wrench_source.hpp"
#include "tools/sim/world/world_driver.hpp"

namespace palpa::sim {

// The world's time, as the fingertip emulator reads it.
class WorldTactileClock final : public tactile::SimClock {
 public:
  explicit WorldTactileClock(const World& world) : world_(world) {}
  double now() const override { return world_.time(); }

 private:
  const World& world_;
};

// Finger 1 or 2 of the world: brings the world to the driver's present (the emulator's t is the
// same clock, but the driver's present may lag it when the world cannot keep up), then returns that
// finger's sensor reading.
class WorldWrenchSource final : public tactile::WrenchSource {
 public:
  WorldWrenchSource(WorldDriver& driver, int finger) : driver_(driver), finger_(finger) {}
  tactile::Wrench wrench_at(double /*t*/) override {
    driver_.sync();
    return driver_.world().reading(finger_);
  }

 private:
  WorldDriver& driver_;
  int finger_;
};

// The linear map de-biased volts → wrench that `calibration` computes (exact for a linear matrix
// and for the simulated fingers' NET_FILE, which computes a matrix too; the linearisation at zero
// volts for a genuinely non-linear network). Fails if the calibration is not finite there.
Result<tactile::LinearMatrix> linearise(const palpa::tactile::Calibration& calibration);

// The forward model of a simulated fingertip that palpad reads with `calibration`: V = pinv(C)·w +
// rest, quantised, with no effects of its own (the world adds them). palpad's calibrated wrench is
// then the world's reading up to the quantisation.
Result<tactile::FingerModel> forward_model_for(const palpa::tactile::Calibration& calibration,
                                               std::uint64_t seed);

}  // namespace palpa::sim
