#include "tools/sim/world/world_driver.hpp"

#include <cmath>

namespace palpa::sim {

WorldDriver::WorldDriver(World& world, std::function<double()> now)
    : world_(world), now_(std::move(now)) {}

void WorldDriver::set_joint_source(std::function<estimation::JointVector()> source) {
  joints_ = std::move(source);
  world_.arm().set_external(static_cast<bool>(joints_));
  last_joints_.reset();
}

void WorldDriver::sync() {
  sync_to(now_());
}

void WorldDriver::sync_to(double t) {
  const double dt = world_.config().dt;
  const double span = t - world_.time();
  if (span < 0.5 * dt) {
    return;
  }
  const auto steps = static_cast<long>(std::floor(span / dt + 0.5));
  if (!joints_) {
    world_.advance_to(t);
    return;
  }
  const estimation::JointVector now = joints_();
  const estimation::JointVector from = last_joints_.value_or(now);
  const estimation::JointVector rate = (now - from) / (static_cast<double>(steps) * dt);
  for (long k = 1; k <= steps; ++k) {
    const double s = static_cast<double>(k) / static_cast<double>(steps);
    world_.arm().set_state(from + s * (now - from), rate);
    world_.step();
  }
  last_joints_ = now;
}

}  // namespace palpa::sim
