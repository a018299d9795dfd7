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

struct Catalog {
  int version = 1;
  PadSpec pad;
  SensorSpec sensor;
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
