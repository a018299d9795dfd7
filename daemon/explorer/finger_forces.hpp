// The grip as the fingertips and the gripper feel it (physics.md §1): the tared normal force of a
// fingertip (a squeeze reads negative Fz in its sensor frame), the two fingertips' mean, and the
// largest of all grip readings. Inline, allocation-free: used on the FRI cycle.
#pragma once

#include <algorithm>

#include "daemon/explorer/explorer.hpp"

namespace palpa::daemon::explorer {

inline double normal_force(const estimation::Wrench& w, const estimation::Wrench& tare) noexcept {
  return -(w(2) - tare(2));
}

inline double mean_normal(const CycleInput& in,
                          const std::array<estimation::Wrench, 2>& tare) noexcept {
  return 0.5 * (normal_force(in.fingers[0].wrench, tare[0]) +
                normal_force(in.fingers[1].wrench, tare[1]));
}

// The gripper's own reading or either fingertip's, whichever is largest (for
// limits.max_grip_force).
inline double grip_measure(const CycleInput& in,
                           const std::array<estimation::Wrench, 2>& tare) noexcept {
  const double f1 = normal_force(in.fingers[0].wrench, tare[0]);
  const double f2 = normal_force(in.fingers[1].wrench, tare[1]);
  return std::max({in.gripper.force, f1, f2});
}

}  // namespace palpa::daemon::explorer
