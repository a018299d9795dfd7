// The checks every cycle of a run passes before its stage is stepped (physics.md §4): FRI
// commanding, the gripper and both fingertips alive and fresh, forces, moments and the grip within
// the limits, finite joints, the run time, and rotational slip while the object is carried
// (physics.md §3.1). Allocation-free: on the FRI cycle.
#pragma once

#include <array>

#include "daemon/explorer/explorer.hpp"
#include "daemon/explorer/options.hpp"

namespace palpa::daemon::explorer {

// The abort reason of a run the FRI command guard stopped.
inline constexpr const char* kGuardStopReason = "FRI command guard stop";

struct SafetyInput {
  const CycleInput& in;
  const std::array<estimation::Wrench, 2>& tare;  // the run's free-air tare (zero before it)
  double now = 0.0;                               // run clock, s
  bool carried = false;                           // rotate: the object is held up (pose stages)
};

// The reason to abort (a static string), or nullptr. `slip_run` counts the cycles in a row at the
// pads' torsional capacity: kept from cycle to cycle, reset here when nothing is carried.
const char* safety_check(const SafetyInput& s, const ExplorerOptions& o, int& slip_run) noexcept;

}  // namespace palpa::daemon::explorer
