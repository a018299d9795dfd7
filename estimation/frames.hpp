// Finger wrenches to the grasp frame (physics.md §1), and the sensor corrections of physics.md §2
// that every estimator shares: the free-air tare and the normal-to-shear crosstalk.
#pragma once

#include <Eigen/Core>

#include <array>

#include "estimation/trace.hpp"
#include "palpa/result.hpp"

namespace palpa::estimation {

inline constexpr double kGravity = 9.81;  // m/s², g_b = [0, 0, -kGravity]

Eigen::Matrix3d skew(const Eigen::Vector3d& v);

// R_s→g of finger 1 (identity) or 2 (diag(-1, 1, -1)).
Eigen::Matrix3d sensor_to_grasp_rotation(int finger);

// One finger's wrench (in its sensor frame) expressed in the grasp frame, moments about the grasp
// origin; d_f is the distance between the two sensor origins.
Wrench finger_to_grasp(const Wrench& w, int finger, double d_f);

// The wrench on the pair: the sum of both fingers in the grasp frame.
Wrench grasp_wrench(const Wrench& f1, const Wrench& f2, double d_f);

// Gravity in the grasp frame, g_g = R_b→gᵀ g_b.
Eigen::Vector3d gravity_in_grasp(const Eigen::Matrix3d& rotation_base_grasp);

// Per-finger correction: w_true = w - offset, then Fx -= cx·Fz, Fy -= cy·Fz (both on tared values).
struct SensorCorrection {
  std::array<Wrench, 2> offset{Wrench::Zero(), Wrench::Zero()};
  std::array<Eigen::Vector2d, 2> crosstalk{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  std::size_t tare_samples = 0;
  std::size_t crosstalk_samples = 0;

  Wrench apply(const Wrench& w, int finger) const;
};

// Offsets from the free-air samples at the start of the first phase (before the contact event, or
// before the force rises where there is none). Fails when the trace has no such samples.
Result<SensorCorrection> free_air_tare(const Trace& trace);

// Fits the Fz→Fx/Fy crosstalk of each finger (slope of tared shear on tared normal force) on the
// samples of `squeeze` and `pad_calibration`, where the true shear is zero. Leaves the crosstalk
// zero (and returns false) when the normal force there spans less than `min_span` newtons.
bool calibrate_crosstalk(const Trace& trace, SensorCorrection& correction, double min_span = 1.0);

// Grip force of one sample: the mean of both fingers' tared normal forces, −Fz.
double grip_force(const Sample& s, const SensorCorrection& correction);

}  // namespace palpa::estimation
