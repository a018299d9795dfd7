// The realistic world (issue 19 item 1): effects a real cell has and physics.md's model does not,
// so that palpa's estimators are tested on data that do not follow their own model. The catalog's
// `realism:` block (catalog.hpp, RealismSpec) switches them and sizes them; docs/sim.md ("The
// realistic world") says where each magnitude comes from. Per world, everything is drawn from the
// seed once (RealismDraws); the stateful parts live in SensorRealism (per finger) and in
// pad_creep.hpp (the contact's creep and hysteresis).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <random>

#include "robot/kinematics.hpp"
#include "tools/sim/world/catalog.hpp"
#include "tools/sim/world/sensor_effects.hpp"

namespace palpa::sim {

// One finger's departures from physics.md §2: a 6×6 crosstalk beyond its Fz→Fx/Fy (shear into
// normal, forces into moments, moments into forces, moments into each other) and a random walk of
// the moment offsets (physics.md §2 has the force offsets walk only).
struct SensorRealismParams {
  Eigen::Matrix<double, 6, 6> crosstalk = Eigen::Matrix<double, 6, 6>::Zero();  // reading += C·w
  double moment_drift_per_sqrt_min = 0.0;                                       // N·m/√min
};

// Everything the realistic world draws from the seed, before the first step.
struct RealismDraws {
  std::array<SensorRealismParams, 2> sensors;
  std::array<std::uint64_t, 2> sensor_seeds{};
  // The tool's true rotation is the nominal one (configuration, trace header) times this one.
  Eigen::Matrix3d tool_misalignment = Eigen::Matrix3d::Identity();
  estimation::JointVector joint_offset = estimation::JointVector::Zero();  // true = measured + this
  // Unit direction (grasp x–y plane) of the support's shear on the fingers while the object rests.
  Eigen::Vector2d support_direction = Eigen::Vector2d::UnitY();
  double support_shear = 0.0;  // share of the grip force

  // All zero (identity) when spec.enabled is false, so that the world is physics.md's.
  RealismDraws(const RealismSpec& spec, std::uint64_t seed);
};

// The per-finger sensor part: applied to the true wrench before physics.md §2's effects, the
// moment walk after them.
class SensorRealism {
 public:
  SensorRealism(const SensorRealismParams& params, std::uint64_t seed);

  // The wrench the sensing element sees: w + C·w.
  Wrench crosstalk(const Wrench& truth) const { return truth + params_.crosstalk * truth; }
  // Advances the moment offsets' walk by dt (s) and returns them (a wrench with zero forces).
  Wrench moment_drift(double dt);
  const SensorRealismParams& params() const { return params_; }

 private:
  SensorRealismParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d drift_ = Eigen::Vector3d::Zero();
};

// Gradual translational slip of a carried object before it falls: beyond `slip_onset` of the
// grip's hold capacity the object creeps along the pads, at slip_rate·((ratio − onset)/(1 −
// onset))². Returns the displacement (grasp frame, in the pads' x–y plane) for one step.
Eigen::Vector3d slip_step(const RealismSpec& spec, const Eigen::Vector3d& load_in_grasp,
                          double hold_capacity, double dt);

// A recorded trace's fingertip reading as the 12-bit taxels make it: rounded to the quantum of
// each component (forces and moments apart). A zero quantum leaves the component as it is.
Wrench quantise(const Wrench& w, double force_quantum, double moment_quantum);

}  // namespace palpa::sim
