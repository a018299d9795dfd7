// Coverage of palpa's spreads on the realistic world (issue 19 item 3): many seeds × catalog
// objects, each a fresh in-process world (tools/sim/world/) recorded by record_exploration and
// estimated by estimate_trace (what `palpactl estimate` runs); per estimate, the share of runs
// whose error is within 2 reported stds, the RMS of error/std and the accuracy (mean and worst
// |error|). The `coverage_table` program prints it (docs/estimation.md "Coverage on the realistic
// world"), tests/sim/coverage_test.cpp holds it within [90 %, 99.9 %].
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "palpa/result.hpp"
#include "tools/sim/world/catalog.hpp"

namespace palpa::coverage {

struct CoverageOptions {
  int seeds = 10;                    // per object
  std::uint64_t first_seed = 1000;   // seeds first_seed … first_seed + seeds − 1
  std::vector<std::string> objects;  // empty: every catalog object
  double sigmas = 2.0;               // the coverage interval, in reported stds
  bool list_outside = false;         // format_report lists every run outside the interval
};

// One estimate's tally over the runs that reported it.
struct Tally {
  std::string name;
  std::string unit;     // of the errors below
  double scale = 1.0;   // errors are multiplied by it for printing (SI → unit)
  int runs = 0;         // runs that reported a value with a finite spread
  int missing = 0;      // runs that had the quantity but reported null (or an infinite spread)
  int covered = 0;      // |error| ≤ sigmas·std
  double sum_z2 = 0.0;  // Σ (error/std)²
  double sum_abs_error = 0.0;
  double worst_abs_error = 0.0;
  std::string worst_run;             // object and seed of the worst error
  std::vector<std::string> outside;  // runs outside sigmas·std: run and error/std

  void add(double error, double std, const std::string& run, double sigmas);
  double coverage() const { return runs > 0 ? static_cast<double>(covered) / runs : 0.0; }
  double rms_z() const;
  double mean_abs_error() const { return runs > 0 ? sum_abs_error / runs : 0.0; }
};

struct CoverageReport {
  int runs = 0;
  std::vector<std::string> failed;  // recordings that failed, with the reason
  std::vector<Tally> tallies;       // mass, COM x, y, z, k (linear), secant (power), n, μ_s, μ_k
  int rigid_runs = 0;
  int rigid_reported_rigid = 0;
  std::map<std::string, int> warnings;  // estimate warnings (their text up to the first ':')

  const Tally* find(const std::string& name) const;
};

// Runs every object × seed of `catalog` as `options` say; the catalog's realism block as it is
// (the caller switches it on for the realistic world).
Result<CoverageReport> run_coverage(const sim::Catalog& catalog, const CoverageOptions& options);

// The coverage table and the accuracy table (Markdown), then the failures and warnings.
std::string format_report(const CoverageReport& report, const CoverageOptions& options);

}  // namespace palpa::coverage
