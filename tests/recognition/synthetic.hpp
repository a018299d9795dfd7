// Synthetic explorations of objects with known features, for the recognition tests.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "estimation/recognition/recognizer.hpp"

namespace palpa::recognition::testing {

struct Truth {
  std::string label;
  double mass, stiffness, mu_s, mu_k;  // stiffness <= 0: rigid
};

// Well separated (≥ 10 % apart in mass or stiffness, ≥ 0.1 in μ).
inline std::vector<Truth> synthetic_objects() {
  return {{"alpha", 0.15, 1800.0, 0.60, 0.45},
          {"bravo", 0.25, 4000.0, 0.70, 0.55},
          {"charlie", 0.30, 3000.0, 0.45, 0.35},
          {"delta", 0.35, -1.0, 0.90, 0.75}};
}

// One exploration of `t`: relative noise 0.3 % in mass, 1 % in stiffness, 0.01 in μ, with the
// per-estimate spreads an estimator would report.
inline Features draw(const Truth& t, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Features f;
  f.mass = Measured{t.mass * (1.0 + 0.003 * n(rng)), 0.003 * t.mass};
  if (t.stiffness > 0.0) {
    f.stiffness = Measured{t.stiffness * (1.0 + 0.01 * n(rng)), 0.01 * t.stiffness};
  } else {
    f.rigid = true;
  }
  f.mu_s = Measured{t.mu_s + 0.01 * n(rng), 0.01};
  f.mu_k = Measured{t.mu_k + 0.01 * n(rng), 0.01};
  return f;
}

inline std::vector<LabelledFeatures> training_set(int trials, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<LabelledFeatures> out;
  for (const auto& t : synthetic_objects()) {
    for (int i = 0; i < trials; ++i) {
      out.push_back({t.label, draw(t, rng)});
    }
  }
  return out;
}

}  // namespace palpa::recognition::testing
