// palpa's reported spreads cover the truth on the realistic world (issue 19 item 3): every catalog
// object at several seeds, each recorded from a fresh in-process world with config/catalog.yaml's
// realism block on and estimated as `palpactl estimate` does; per estimate the share of runs with
// |error| ≤ 2 reported stds must lie in [90 %, 99.9 %] — below, the spread claims more than the
// estimator achieves; above, it is wider than honest (with fewer than 1000 runs: at least one run
// outside, which an honest 2σ interval has in all but 1 % of 100-run samples). The seeds are not
// those of the docs' table (tools/coverage/main.cpp, --first-seed 1000), so the test is a second,
// independent sample. The tables are printed.
#include <gtest/gtest.h>

#include <iostream>
#include <string>

#include "tests/sim/world_helpers.hpp"
#include "tools/coverage/coverage_runs.hpp"

namespace palpa::coverage {
namespace {

constexpr double kLowest = 0.90;
constexpr double kHighest = 0.999;
// Below this many runs an estimate's coverage is printed, not held (the power-law objects).
constexpr int kRunsToJudge = 30;
// The upper bound needs a run outside: an honest 2σ interval leaves all of n runs inside with
// probability 0.954ⁿ, 15 % at 40 runs, 1 % at 100. Below 100 runs only the lower bound is held.
constexpr int kRunsToJudgeWidth = 100;

TEST(Coverage, RealisticWorldSpreadsCoverTheTruth) {
  sim::Catalog catalog = sim::testing::shipped_catalog();
  ASSERT_TRUE(catalog.realism.enabled) << "config/catalog.yaml's realism block is off";
  CoverageOptions options;
  options.seeds = 20;
  options.first_seed = 5000;
  auto report = run_coverage(catalog, options);
  ASSERT_TRUE(report.ok()) << report.error().message;
  std::cout << format_report(*report, options);

  EXPECT_TRUE(report->failed.empty()) << report->failed.size() << " recordings failed";
  EXPECT_EQ(report->rigid_reported_rigid, report->rigid_runs);
  for (const char* name :
       {"mass", "COM x", "COM y", "COM z", "stiffness k (linear)", "mu_s", "mu_k"}) {
    const Tally* t = report->find(name);
    ASSERT_NE(t, nullptr) << name;
    ASSERT_GE(t->runs, kRunsToJudge) << name << ": too few runs reported it";
    EXPECT_GE(t->coverage(), kLowest) << name << ": " << t->covered << " of " << t->runs
                                      << " within 2 std, RMS error/std " << t->rms_z();
    EXPECT_LE(t->coverage(), kHighest) << name << ": " << t->covered << " of " << t->runs
                                       << " within 2 std, RMS error/std " << t->rms_z();
    // A null where the quantity exists is an estimator failure, not a covered run.
    EXPECT_LE(t->missing, t->runs / 20) << name << ": " << t->missing << " runs reported null";
  }
  for (const char* name : {"stiffness secant at 5 N (power)", "stiffness exponent n (power)"}) {
    const Tally* t = report->find(name);
    ASSERT_NE(t, nullptr) << name;
    if (t->runs >= kRunsToJudge) {
      EXPECT_GE(t->coverage(), kLowest) << name << ": " << t->covered << " of " << t->runs;
    }
    if (t->runs >= kRunsToJudgeWidth) {
      EXPECT_LE(t->coverage(), kHighest) << name << ": " << t->covered << " of " << t->runs;
    }
  }
}

}  // namespace
}  // namespace palpa::coverage
