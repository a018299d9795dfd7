#include "tools/sim/world/pad_creep.hpp"

#include <algorithm>
#include <cmath>

namespace palpa::sim {

PadCreep::PadCreep(const RealismSpec& spec)
    : enabled_(spec.enabled),
      creep_(spec.pad_creep),
      creep_time_(spec.pad_creep_time),
      hysteresis_(spec.pad_hysteresis),
      hysteresis_width_(spec.pad_hysteresis_width) {}

void PadCreep::reset() {
  relaxed_ = 0.0;
  branch_ = 0.0;
  last_closure_ = 0.0;
}

double PadCreep::force(double elastic, double closure, bool regulated, double dt) {
  if (!enabled_) {
    return elastic;
  }
  if (!(elastic > 0.0)) {
    // Out of contact the pads recover: no memory carries into the next contact.
    reset();
    return elastic;
  }
  // Dahl: the branch moves towards the sign of the closing motion within hysteresis_width.
  const double d = closure - last_closure_;
  last_closure_ = closure;
  if (hysteresis_width_ > 0.0 && d != 0.0) {
    const double direction = d > 0.0 ? 1.0 : -1.0;
    branch_ += std::abs(d) / hysteresis_width_ * (direction - branch_);
    branch_ = std::clamp(branch_, -1.0, 1.0);
  }
  if (regulated) {
    // The force loop keeps the force: the creep goes into the width, and the relaxation starts
    // afresh from the width where position control takes over (no step in the force).
    relaxed_ = 0.0;
    return elastic;
  }
  // Standard linear solid: the relaxed part follows creep·elastic with the creep time.
  if (creep_time_ > 0.0) {
    relaxed_ += (creep_ * elastic - relaxed_) * std::min(1.0, dt / creep_time_);
  }
  return std::max(0.0, elastic * (1.0 + hysteresis_ * branch_) - relaxed_);
}

}  // namespace palpa::sim
