// The object catalog of the simulated cell (format of config/catalog.yaml, physics.md §5): the pad
// pair, the fingertip sensor figures of physics.md §2 and the objects with their ground truth.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "palpa/result.hpp"

namespace palpa::sim {

// The two pads together, in series: f = k·dⁿ (physics.md §3.2); shear stiffness per finger.
struct PadSpec {
  double k = 5.3e6;  // N/mⁿ
  double n = 2.0;
  double shear_stiffness = 2500.0;  // N/m per finger, tangential, before slip
};

// Per-finger sensor figures (physics.md §2); the world draws each finger's own values from them.
struct SensorSpec {
  double noise_force = 0.03;   // N, 1 σ per sample and axis
  double noise_moment = 5e-4;  // N·m
  double bias_force = 0.3;     // N, bound of the constant per-axis offset
  double bias_moment = 3e-3;   // N·m
  double crosstalk = 0.03;     // bound of the share of Fz leaking into Fx and Fy
  double drift_force = 0.01;   // N per √minute, random walk of the force offset
  double rate = 500.0;         // frames per second per finger
};

enum class StiffnessKind { kRigid, kLinear, kPower };

// The object's own compliance, f = k·δⁿ (n = 1 for linear); a rigid object does not compress.
struct StiffnessSpec {
  StiffnessKind kind = StiffnessKind::kRigid;
  double k = 0.0;  // N/mⁿ
  double n = 1.0;
};

struct FrictionSpec {
  double mu_s = 0.0;
  double mu_k = 0.0;
  double sigma = 0.0;  // N·s/m per finger, viscous
};

struct ObjectSpec {
  std::string name;
  double mass = 0.0;            // kg
  std::array<double, 3> com{};  // m, grasp frame at the nominal grasp
  double width = 0.0;           // m, size along the grasp line at rest
  StiffnessSpec stiffness;
  FrictionSpec friction;
};

// The realistic world's effects outside physics.md's model (realism.hpp, docs/sim.md "The
// realistic world"): bounds and figures the world draws each seed's own values from. Without a
// `realism:` block in the catalog, or with `enabled: false`, the world is physics.md's model.
struct RealismSpec {
  bool enabled = false;
  // Fingertip sensors, per finger: random walk of the moment offsets, and bounds of the 6×6
  // crosstalk entries beyond physics.md's Fz→Fx/Fy (each drawn uniform within ±bound).
  double moment_drift = 1e-4;            // N·m per √minute
  double crosstalk_force = 0.005;        // shear into normal, and between the shears
  double crosstalk_force_moment = 1e-4;  // m: N·m of moment per N of force
  double crosstalk_moment_force = 0.2;   // 1/m: N of force per N·m of moment
  double crosstalk_moment = 0.005;       // between the moments
  // The contact (pads and object in series) under position control: the force relaxes at
  // constant width by pad_creep of its elastic value with time constant pad_creep_time; loading
  // lies pad_hysteresis above the elastic curve, unloading as far below, the branch changing
  // within pad_hysteresis_width of reversed closing.
  double pad_creep = 0.005;
  double pad_creep_time = 3.0;  // s
  double pad_hysteresis = 0.005;
  double pad_hysteresis_width = 5e-5;  // m
  // The arm: the tool's true rotation is off the nominal one by this angle about a random axis;
  // each joint's true angle is the measured one plus an offset uniform within ±joint_offset_deg.
  double tool_misalignment_deg = 0.5;
  double joint_offset_deg = 0.02;
  // Resting on its support, the support's friction puts up to this share of the grip force on the
  // fingers as shear, in a drawn direction of the grasp x–y plane.
  double support_shear = 0.002;
  // Recorded traces (trace_recorder.hpp): each reading rounded to these quanta.
  double quantisation_force = 0.004;  // N
  double quantisation_moment = 4e-5;  // N·m
  // Carried: beyond slip_onset of the grip's hold capacity (2 μ_s f) the object creeps along the
  // pads, at slip_rate when the load reaches the capacity.
  double slip_onset = 0.8;
  double slip_rate = 1e-3;  // m/s
};

struct Catalog {
  int version = 1;
  PadSpec pad;
  SensorSpec sensor;
  RealismSpec realism;
  std::vector<ObjectSpec> objects;

  // The object called `name`, or an error listing the names the catalog has.
  Result<ObjectSpec> object(std::string_view name) const;
};

// Strict parsing: every key is checked (an unknown key is an error, so a typo never passes), every
// number finite and in range; errors name the key path ("objects[3].stiffness.k: must be > 0") or
// the line of a YAML syntax error. `origin` (a file name) prefixes the messages.
Result<Catalog> parse_catalog(std::string_view text, std::string_view origin = "catalog");
Result<Catalog> load_catalog(const std::string& path);

}  // namespace palpa::sim
