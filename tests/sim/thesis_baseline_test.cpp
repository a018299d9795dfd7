// The thesis baseline on its own poses (issue 19 item 5): every catalog object explored on the
// realistic world (docs/sim.md) twice per seed, with the thesis's 0–10° poses and with palpa's
// (trace_recorder.hpp, RecordingPlan::poses), each recording told apart by its poses alone
// (estimation/pose_set.hpp). The thesis method runs only on the thesis-pose explorations, palpa on
// both. Prints the per-run errors; holds palpa on its poses ≥ 5× better than the thesis on its own
// in mass, linear stiffness and μ_s, and palpa's spreads honest on the thesis poses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "estimation/estimate_trace.hpp"
#include "estimation/pose_set.hpp"
#include "palpa/sanitizer.hpp"
#include "tests/sim/world_helpers.hpp"
#include "tools/sim/world/trace_recorder.hpp"

namespace palpa::sim {
namespace {

using estimation::Estimate;
using estimation::Method;
using estimation::PoseSet;
using namespace palpa::sim::testing;

constexpr std::uint64_t kFirstSeed = 7000;
// The sanitizer build records several times slower: there one seed of four objects (rigid, linear
// soft, the two extremes of the thesis's mass error). kAddressSanitizer, not __SANITIZE_ADDRESS__,
// which only GCC defines: the sanitizer build is clang's (it took 354 s with all 34 runs).
constexpr int kSeeds = kAddressSanitizer ? 1 : 2;
constexpr bool kEveryObject = !kAddressSanitizer;
bool chosen(const std::string& name) {
  return kEveryObject || name == "resin_block" || name == "denkmit_m" || name == "box_2" ||
         name == "ycb_009_gelatin_box";
}

// Mean |error| of one method on one pose set: mass and linear stiffness relative, μ_s absolute.
struct Errors {
  double mass = 0.0, k = 0.0, mu_s = 0.0;
  int n = 0, n_k = 0;
  // palpa's mass within 2 of its reported stds (on the thesis poses: honest even when poor)
  int mass_covered = 0;
  // COM: the largest |error| of the components reported observable, and their 2-std coverage
  // (printed for docs/estimation.md, not held: the thesis reports no spread worth the name).
  double com_worst = 0.0;
  int com_components = 0, com_covered = 0;

  void add(const Estimate& e, const ObjectSpec& truth, const std::string& run) {
    ASSERT_TRUE(e.mass && e.friction && e.friction->mu_s) << run;
    mass += std::abs(e.mass->value - truth.mass) / truth.mass;
    mass_covered += std::abs(e.mass->value - truth.mass) <= 2.0 * e.mass->std ? 1 : 0;
    mu_s += std::abs(*e.friction->mu_s - truth.friction.mu_s);
    ++n;
    if (e.com) {
      double worst = 0.0;
      for (std::size_t a = 0; a < 3; ++a) {
        if (e.com->value[a]) {
          const double error = std::abs(*e.com->value[a] - truth.com[a]);
          worst = std::max(worst, error);
          ++com_components;
          com_covered += error <= 2.0 * e.com->std[a] ? 1 : 0;
        }
      }
      com_worst += worst;
    }
    if (truth.stiffness.kind == StiffnessKind::kLinear) {
      ASSERT_TRUE(e.stiffness && e.stiffness->k) << run;
      k += std::abs(*e.stiffness->k - truth.stiffness.k) / truth.stiffness.k;
      ++n_k;
    }
  }
  void print(const char* what) const {
    std::printf(
        "%-28s runs %3d  mass %7.3f %% (%d within 2 std)  COM %.2f mm (%d of %d within 2 std)  "
        "k (linear) %7.3f %%  mu_s %.4f\n",
        what, n, 100.0 * mass / n, mass_covered, 1e3 * com_worst / n, com_covered, com_components,
        100.0 * k / n_k, mu_s / n);
  }
};

TEST(SimThesisBaseline, OnlyOnThesisPosesAndPalpaBetterOnItsOwn) {
  const Catalog catalog = shipped_catalog();
  ASSERT_TRUE(catalog.realism.enabled);
  Errors thesis_on_thesis, palpa_on_thesis, palpa_on_palpa;
  int objects = 0;
  for (const auto& object : catalog.objects) {
    if (!chosen(object.name)) {
      continue;
    }
    ++objects;
    for (int i = 0; i < kSeeds; ++i) {
      const std::uint64_t seed = kFirstSeed + static_cast<std::uint64_t>(i);
      const std::string run = object.name + " seed " + std::to_string(seed);
      for (const PoseSet poses : {PoseSet::kThesis, PoseSet::kPalpa}) {
        World world(config_for(object.name, seed));
        RecordingPlan plan;
        plan.poses = poses;
        auto trace = record_exploration(world, plan);
        ASSERT_TRUE(trace) << run << ": " << trace.error().message;
        ASSERT_EQ(estimation::pose_set_of(*trace), poses) << run;
        estimation::EstimationOptions palpa;
        const Estimate p = estimation::estimate_trace(*trace, run, palpa);
        if (poses == PoseSet::kThesis) {
          estimation::EstimationOptions thesis;
          thesis.method = Method::kThesis;
          const Estimate t = estimation::estimate_trace(*trace, run, thesis);
          thesis_on_thesis.add(t, object, run);
          palpa_on_thesis.add(p, object, run);
          std::printf("%-32s thesis poses: mass %% palpa %+7.2f thesis %+7.2f  mu_s thesis %+.3f\n",
                      run.c_str(), 100.0 * (p.mass->value - object.mass) / object.mass,
                      100.0 * (t.mass->value - object.mass) / object.mass,
                      *t.friction->mu_s - object.friction.mu_s);
        } else {
          palpa_on_palpa.add(p, object, run);
        }
      }
    }
  }
  thesis_on_thesis.print("thesis on the thesis poses");
  palpa_on_thesis.print("palpa on the thesis poses");
  palpa_on_palpa.print("palpa on its own poses");
  ASSERT_EQ(thesis_on_thesis.n, objects * kSeeds);
  ASSERT_GE(objects, 4);
  // palpa's mass spread is honest on the thesis's poses too, where its error is large (the arc
  // hardly separates mass from the bias: physics.md §3.1's Cramér–Rao bound of ≈ 4 %).
  EXPECT_GE(palpa_on_thesis.mass_covered, 0.9 * palpa_on_thesis.n);
  // Each method on its own exploration.
  EXPECT_LT(palpa_on_palpa.mass * 5, thesis_on_thesis.mass);
  EXPECT_LT(palpa_on_palpa.k * 5, thesis_on_thesis.k);
  EXPECT_LT(palpa_on_palpa.mu_s * 5, thesis_on_thesis.mu_s);
  // On the same thesis-pose explorations palpa's estimators are still better (its stiffness and
  // friction do not depend on the poses; its mass has the bias term the thesis's lacks).
  EXPECT_LT(palpa_on_thesis.mass, thesis_on_thesis.mass);
  EXPECT_LT(palpa_on_thesis.k * 5, thesis_on_thesis.k);
  EXPECT_LT(palpa_on_thesis.mu_s * 5, thesis_on_thesis.mu_s);
}

}  // namespace
}  // namespace palpa::sim
