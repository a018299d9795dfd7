#include "estimation/pose_set.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

namespace palpa::estimation {

std::string_view pose_set_name(PoseSet p) {
  return p == PoseSet::kThesis ? "thesis" : "palpa";
}

PoseSet pose_set_of(const Trace& trace) {
  // The last rotate sample of each step: the end of its hold.
  std::map<int, Eigen::Matrix3d> last;
  for (const Sample& s : trace.samples) {
    if (s.phase == Phase::kRotate && s.rotation) {
      last[s.step] = *s.rotation;
    }
  }
  if (last.size() < 2) {
    return PoseSet::kPalpa;
  }
  constexpr double kDeg = std::numbers::pi / 180.0;
  const double largest = kThesisTiltsDeg.back() * kDeg + kPoseSetAngleTolerance;
  const Eigen::Matrix3d first = last.begin()->second;
  std::optional<Eigen::Vector3d> axis;
  for (const auto& [step, rotation] : last) {
    const Eigen::AngleAxisd turn(first.transpose() * rotation);
    if (turn.angle() > largest) {
      return PoseSet::kPalpa;
    }
    if (turn.angle() <= kPoseSetAngleTolerance) {
      continue;
    }
    if (!axis) {
      axis = turn.axis();
      continue;
    }
    // The same axis in the same sense: the thesis turns one way, 0 → 10°; turns to both sides
    // (palpa's planner can end at ±10° about one axis) balance gravity and are palpa's.
    const double off = std::acos(std::clamp(axis->dot(turn.axis()), -1.0, 1.0));
    if (off > kPoseSetAxisTolerance) {
      return PoseSet::kPalpa;
    }
  }
  return axis ? PoseSet::kThesis : PoseSet::kPalpa;
}

}  // namespace palpa::estimation
