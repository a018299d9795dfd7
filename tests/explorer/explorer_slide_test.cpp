// Friction from a slide phase recorded by the explorer (tests/explorer's in-process run of
// denkmit_m in palpa-sim's world, contact and slide phases kept, numbers rounded to 6 digits):
// a hold of 1 s before the first motion, a slow step along grasp −y and a fast one back, each
// followed by its `stop` and a 2 s hold, velocities with float noise near zero. The independent
// simulator's traces have a different timing and grip, so this shape is checked on its own.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "estimation/estimate_trace.hpp"
#include "estimation/friction.hpp"
#include "estimation/trace.hpp"

namespace palpa::estimation {
namespace {

namespace fs = std::filesystem;

Trace explorer_trace() {
  const fs::path path = fs::path(PALPA_TEST_DATA_DIR) / "traces/explorer.denkmit_m.slide.jsonl";
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  auto trace = read_trace(in);
  EXPECT_TRUE(trace.ok()) << (trace.ok() ? "" : trace.error().message);
  return trace.ok() ? *trace : Trace{};
}

// The world's truth for denkmit_m (tools/sim/world catalog): μ_s 0.82, μ_k 0.66.
constexpr double kMuS = 0.82;
constexpr double kMuK = 0.66;

TEST(EstimationExplorerSlide, FrictionOfTheExplorersSlidePhase) {
  const Trace trace = explorer_trace();
  ASSERT_FALSE(trace.samples.empty());
  const Estimate e = estimate_trace(trace, "explorer.denkmit_m.slide");
  ASSERT_TRUE(e.friction && e.friction->mu_s && e.friction->mu_k);
  EXPECT_NEAR(*e.friction->mu_s, kMuS, 0.05);
  EXPECT_NEAR(*e.friction->mu_k, kMuK, 0.05);
}

TEST(EstimationExplorerSlide, BothStepsFindTheSlidingAndTheHold) {
  const Trace trace = explorer_trace();
  ASSERT_FALSE(trace.samples.empty());
  auto tare = free_air_tare(trace);
  ASSERT_TRUE(tare.ok()) << tare.error().message;
  const auto samples = slide_samples(trace, *tare);
  ASSERT_FALSE(samples.empty());
  // The tared normal force of the pair is the world's 6 N slide grip.
  double normal = 0.0;
  for (const auto& s : samples) {
    normal += s.normal;
  }
  normal /= static_cast<double>(samples.size());
  EXPECT_NEAR(normal, 6.0, 0.3);
  // The friction estimator on these samples alone.
  const auto f = estimate_friction(samples, Method::kPalpa);
  ASSERT_TRUE(f.ok()) << f.error().message;
  ASSERT_TRUE(f->mu_k && f->mu_s);
  EXPECT_NEAR(*f->mu_k, kMuK, 0.05);
  EXPECT_NEAR(*f->mu_s, kMuS, 0.05);
  EXPECT_GT(*f->mu_s, *f->mu_k);
}

}  // namespace
}  // namespace palpa::estimation
