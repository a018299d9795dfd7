// Which rotate poses an exploration used (physics.md §3.1): the source thesis's 0–10° in 2.5° steps
// about one sensor axis, or another set (palpa's cross). The thesis's mass/COM method is a
// baseline only on its own poses, so every palpa-vs-thesis comparison asks this first. A trace's
// header does not say (trace-v1.md); the answer comes from the poses themselves.
#pragma once

#include <array>
#include <numbers>
#include <string_view>

#include "estimation/trace.hpp"

namespace palpa::estimation {

enum class PoseSet {
  kPalpa,   // anything that is not the thesis's one-axis arc (palpa's cross, the planner's sets)
  kThesis,  // 0, 2.5, 5, 7.5, 10° about one sensor axis
};
std::string_view pose_set_name(PoseSet p);

// The thesis's rotate poses (physics.md §3.1), about sensor 1's x axis (= grasp x: R_s1→g = I),
// the axis of the shared thesis-pose traces (traces README).
inline constexpr std::array<double, 5> kThesisTiltsDeg = {0.0, 2.5, 5.0, 7.5, 10.0};

// The rule: a trace holds the thesis's poses when it has at least two rotate poses and every
// pose's rotation from the first (R_0ᵀ R_i, the body-frame turn) is at most the thesis's largest
// tilt plus kPoseSetAngleTolerance, with all turns larger than that tolerance about one common
// axis in one sense (within kPoseSetAxisTolerance): a one-sided arc. A pose's rotation is its last
// rotate sample's R (the end of its hold). Tolerances: the measured poses carry joint-offset and
// encoder errors of ~0.01°. palpa's planner tilts to both sides of every axis by at least 10°, so
// even its smallest set (±10° about one axis, the other left out) is not the thesis's.
inline constexpr double kPoseSetAngleTolerance = 0.5 * std::numbers::pi / 180.0;  // rad
inline constexpr double kPoseSetAxisTolerance = 1.0 * std::numbers::pi / 180.0;   // rad
PoseSet pose_set_of(const Trace& trace);

}  // namespace palpa::estimation
