// The world behind the WSG 50 emulator: implements its FingerModel with the world's gripper, so
// that the fingers' width, speed and grip force come from the contact physics (pads and object).
#pragma once

#include "tools/sim/world/world_driver.hpp"
#include "tools/sim/wsg50/finger_model.hpp"

namespace palpa::sim {

class WorldFingerModel final : public FingerModel {
 public:
  // A grasp gives up `no_part_margin` below its nominal width (as the emulator's kinematic model).
  explicit WorldFingerModel(WorldDriver& driver, double no_part_margin = 0.010);

  void start(const MotionGoal& goal) override;
  void halt() override;
  // The world has one clock: the emulator's dt is not used, the world is brought to the present.
  void advance(double dt) override;
  FingerReading reading() const override;
  MotionOutcome outcome() const override;
  double stroke() const override;

 private:
  WorldDriver& driver_;
  double no_part_margin_;
  bool started_ = false;
  bool halted_ = false;
};

}  // namespace palpa::sim
