#include "tools/sim/world/realism.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace palpa::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// One finger's 6×6 crosstalk: every entry but the diagonal and physics.md's Fz→Fx/Fy (SensorEffects
// draws those) uniform within its block's bound.
Eigen::Matrix<double, 6, 6> draw_crosstalk(const RealismSpec& spec, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::Matrix<double, 6, 6> c = Eigen::Matrix<double, 6, 6>::Zero();
  for (int row = 0; row < 6; ++row) {
    for (int col = 0; col < 6; ++col) {
      const bool force_row = row < 3;
      const bool force_col = col < 3;
      double bound = 0.0;
      if (row == col || (col == 2 && (row == 0 || row == 1))) {
        bound = 0.0;
      } else if (force_row && force_col) {
        bound = spec.crosstalk_force;
      } else if (!force_row && force_col) {
        bound = spec.crosstalk_force_moment;
      } else if (force_row && !force_col) {
        bound = spec.crosstalk_moment_force;
      } else {
        bound = spec.crosstalk_moment;
      }
      c(row, col) = bound * unit(rng);
    }
  }
  return c;
}

}  // namespace

RealismDraws::RealismDraws(const RealismSpec& spec, std::uint64_t seed) {
  if (!spec.enabled) {
    return;
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> around(0.5, 1.5);
  for (auto& s : sensors) {
    s.crosstalk = draw_crosstalk(spec, rng);
    s.moment_drift_per_sqrt_min = spec.moment_drift * around(rng);
  }
  sensor_seeds = {rng(), rng()};
  // A random axis, the full angle: the catalog's figure is the misalignment's size.
  Eigen::Vector3d axis(unit(rng), unit(rng), unit(rng));
  axis = axis.norm() > 1e-9 ? Eigen::Vector3d(axis.normalized()) : Eigen::Vector3d::UnitX();
  tool_misalignment = Eigen::AngleAxisd(spec.tool_misalignment_deg * kDeg, axis).toRotationMatrix();
  for (Eigen::Index j = 0; j < joint_offset.size(); ++j) {
    joint_offset(j) = spec.joint_offset_deg * kDeg * unit(rng);
  }
  const double angle = std::numbers::pi * unit(rng);
  support_direction = Eigen::Vector2d(std::cos(angle), std::sin(angle));
  support_shear = spec.support_shear * 0.5 * (1.0 + 0.5 * (unit(rng) + 1.0));  // [½, 1]·bound
}

SensorRealism::SensorRealism(const SensorRealismParams& params, std::uint64_t seed)
    : params_(params), rng_(seed) {}

Wrench SensorRealism::moment_drift(double dt) {
  const double step = params_.moment_drift_per_sqrt_min * std::sqrt(dt / 60.0);
  for (int i = 0; i < 3; ++i) {
    drift_(i) += step * normal_(rng_);
  }
  Wrench w = Wrench::Zero();
  w.tail<3>() = drift_;
  return w;
}

Eigen::Vector3d slip_step(const RealismSpec& spec, const Eigen::Vector3d& load_in_grasp,
                          double hold_capacity, double dt) {
  if (!spec.enabled || !(spec.slip_rate > 0.0) || !(hold_capacity > 0.0)) {
    return Eigen::Vector3d::Zero();
  }
  const double ratio = load_in_grasp.norm() / hold_capacity;
  if (ratio <= spec.slip_onset) {
    return Eigen::Vector3d::Zero();
  }
  // The pads hold the object in their plane (grasp x–y); it creeps along the load's part there.
  Eigen::Vector3d along(load_in_grasp.x(), load_in_grasp.y(), 0.0);
  if (!(along.norm() > 0.0)) {
    return Eigen::Vector3d::Zero();
  }
  const double x = std::min(1.0, (ratio - spec.slip_onset) / (1.0 - spec.slip_onset));
  return along.normalized() * (spec.slip_rate * x * x * dt);
}

Wrench quantise(const Wrench& w, double force_quantum, double moment_quantum) {
  Wrench q = w;
  for (int i = 0; i < 6; ++i) {
    const double quantum = i < 3 ? force_quantum : moment_quantum;
    if (quantum > 0.0) {
      q(i) = quantum * std::round(w(i) / quantum);
    }
  }
  return q;
}

}  // namespace palpa::sim
