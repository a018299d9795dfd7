#include "tools/sim/world/arm.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace palpa::sim {

Arm::Arm(const ArmSpec& spec, const JointVector& q0)
    : spec_(spec), limits_(estimation::joint_limits()), q_(q0), command_(q0) {}

void Arm::set_state(const JointVector& q, const JointVector& qd) {
  q_ = q;
  qd_ = qd;
}

void Arm::step(double dt) {
  if (external_) {
    return;
  }
  const double w = spec_.bandwidth;
  at_limit_ = false;
  for (int i = 0; i < estimation::kJointCount; ++i) {
    const double vmax = spec_.max_speed_deg(i) * std::numbers::pi / 180.0;
    // A non-finite command is never followed (the controller would refuse it): hold position.
    const double target = std::isfinite(command_(i)) ? command_(i) : q_(i);
    const double acc = w * w * (target - q_(i)) - 2.0 * w * qd_(i);
    // Semi-implicit Euler: stable for w·dt well below 1.
    qd_(i) = std::clamp(qd_(i) + acc * dt, -vmax, vmax);
    q_(i) += qd_(i) * dt;
    if (std::abs(q_(i)) > limits_(i)) {
      q_(i) = std::copysign(limits_(i), q_(i));
      qd_(i) = 0.0;
      at_limit_ = true;
    }
  }
}

}  // namespace palpa::sim
