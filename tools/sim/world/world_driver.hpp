// Runs the world on one clock: every emulator asks the driver to bring the world up to the present
// before it reads or commands it, so that the three devices see one world at one time (in palpa-sim
// the FRI controller's clock, `--speed`). Single-threaded: call it from the io_context's thread
// only.
#pragma once

#include <functional>
#include <optional>

#include "tools/sim/world/world.hpp"

namespace palpa::sim {

class WorldDriver {
 public:
  // `now`: the world time the present corresponds to (the controller emulator's ticks in
  // palpa-sim, a manual time in tests).
  WorldDriver(World& world, std::function<double()> now);

  // The joints come from another model (the FRI emulator): the arm is put on the line between the
  // joints seen at the last sync and the ones now, step by step, so that the grasp point moves
  // smoothly however coarse the syncs are.
  void set_joint_source(std::function<estimation::JointVector()> source);

  // Advances the world to the clock's present (or to world time t).
  void sync();
  void sync_to(double t);

  World& world() { return world_; }
  const World& world() const { return world_; }

 private:
  World& world_;
  std::function<double()> now_;
  std::function<estimation::JointVector()> joints_;
  std::optional<estimation::JointVector> last_joints_;
};

}  // namespace palpa::sim
