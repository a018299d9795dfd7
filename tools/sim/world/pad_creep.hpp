// Creep and hysteresis of the contact (the silicone pads and the object in series), outside
// physics.md §3.2–3.3's elastic model (issue 19 item 1, docs/sim.md "The realistic world"): under
// position control the grip force relaxes at constant width (a standard linear solid: the force
// loses `creep` of its elastic value with time constant `creep_time`), and loading runs
// `hysteresis` above the elastic curve, unloading as far below (a Dahl element that changes branch
// within `hysteresis_width` of reversed closing). The elastic curve (ContactModel, the catalog's
// pad and stiffness) is the middle of the loop and the instantaneous response.
#pragma once

#include "tools/sim/world/catalog.hpp"

namespace palpa::sim {

class PadCreep {
 public:
  explicit PadCreep(const RealismSpec& spec);

  // The force the contact really carries this step, from the elastic model's `elastic` at the
  // closure (contact width − width, m; ≤ 0 out of contact). `regulated`: the gripper holds by
  // force control, whose loop keeps the real force at the elastic model's (its width creeps
  // instead); the hysteresis branch still follows the motion.
  double force(double elastic, double closure, bool regulated, double dt);

  void reset();

 private:
  bool enabled_;
  double creep_;
  double creep_time_;
  double hysteresis_;
  double hysteresis_width_;
  double relaxed_ = 0.0;  // N, the relaxed part of the force (the dashpot's)
  double branch_ = 0.0;   // −1 unloading … +1 loading
  double last_closure_ = 0.0;
};

}  // namespace palpa::sim
