#include "tools/coverage/coverage_runs.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "estimation/estimate_trace.hpp"
#include "estimation/recognition/features.hpp"
#include "tools/sim/world/trace_recorder.hpp"
#include "tools/sim/world/world.hpp"

namespace palpa::coverage {
namespace {

enum Row { kMass, kComX, kComY, kComZ, kLinearK, kSecant, kExponent, kMuS, kMuK, kRows };

std::vector<Tally> empty_tallies() {
  std::vector<Tally> t(kRows);
  // Relative errors for mass and stiffness (the objects span 0.03–0.6 kg and 350–8000 N/m).
  t[kMass].name = "mass";
  t[kMass].unit = "%";
  t[kMass].scale = 100.0;
  t[kComX].name = "COM x";
  t[kComX].unit = "mm";
  t[kComX].scale = 1000.0;
  t[kComY].name = "COM y";
  t[kComY].unit = "mm";
  t[kComY].scale = 1000.0;
  t[kComZ].name = "COM z";
  t[kComZ].unit = "mm";
  t[kComZ].scale = 1000.0;
  t[kLinearK].name = "stiffness k (linear)";
  t[kLinearK].unit = "%";
  t[kLinearK].scale = 100.0;
  t[kSecant].name = "stiffness secant at 5 N (power)";
  t[kSecant].unit = "%";
  t[kSecant].scale = 100.0;
  t[kExponent].name = "stiffness exponent n (power)";
  t[kExponent].unit = "";
  t[kExponent].scale = 1.0;
  t[kMuS].name = "mu_s";
  t[kMuS].unit = "";
  t[kMuS].scale = 1.0;
  t[kMuK].name = "mu_k";
  t[kMuK].unit = "";
  t[kMuK].scale = 1.0;
  return t;
}

// An estimate with a finite, positive spread is tallied; a null one, or one without a usable
// spread, counts as missing (never as covered).
void tally(Tally& t, const std::optional<double>& value, const std::optional<double>& std,
           double truth, double relative_to, const std::string& run, double sigmas) {
  if (!value || !std || !std::isfinite(*std) || !(*std > 0.0)) {
    ++t.missing;
    return;
  }
  t.add((*value - truth) / relative_to, *std / relative_to, run, sigmas);
}

void count_warnings(const estimation::Estimate& e, std::map<std::string, int>& counts) {
  for (const auto& w : e.warnings) {
    const auto colon = w.find(':');
    ++counts[colon == std::string::npos ? w : w.substr(0, colon)];
  }
}

}  // namespace

void Tally::add(double error, double std, const std::string& run, double sigmas) {
  ++runs;
  if (std::abs(error) <= sigmas * std) {
    ++covered;
  } else {
    char z[32];
    std::snprintf(z, sizeof z, "%+.2f", error / std);
    outside.push_back(run + " (error/std " + z + ")");
  }
  sum_z2 += (error / std) * (error / std);
  sum_abs_error += std::abs(error);
  if (std::abs(error) > worst_abs_error) {
    worst_abs_error = std::abs(error);
    worst_run = run;
  }
}

double Tally::rms_z() const {
  return runs > 0 ? std::sqrt(sum_z2 / runs) : 0.0;
}

const Tally* CoverageReport::find(const std::string& name) const {
  for (const auto& t : tallies) {
    if (t.name == name) {
      return &t;
    }
  }
  return nullptr;
}

Result<CoverageReport> run_coverage(const sim::Catalog& catalog, const CoverageOptions& options) {
  std::vector<std::string> objects = options.objects;
  if (objects.empty()) {
    for (const auto& o : catalog.objects) {
      objects.push_back(o.name);
    }
  }
  CoverageReport report;
  report.tallies = empty_tallies();
  auto& t = report.tallies;
  for (const auto& name : objects) {
    for (int i = 0; i < options.seeds; ++i) {
      const std::uint64_t seed = options.first_seed + static_cast<std::uint64_t>(i);
      auto config = sim::world_config(catalog, name, seed);
      if (!config) {
        return fail(config.error().message);
      }
      if (auto valid = sim::validate(*config); !valid) {
        return fail(name + ": " + valid.error().message);
      }
      const std::string run = name + " seed " + std::to_string(seed);
      sim::World world(*config);
      auto trace = sim::record_exploration(world);
      ++report.runs;
      if (!trace) {
        report.failed.push_back(run + ": " + trace.error().message);
        continue;
      }
      const auto e = estimation::estimate_trace(*trace, run);
      count_warnings(e, report.warnings);
      const sim::ObjectSpec& truth = config->object;

      tally(t[kMass], e.mass ? std::optional(e.mass->value) : std::nullopt,
            e.mass ? std::optional(e.mass->std) : std::nullopt, truth.mass, truth.mass, run,
            options.sigmas);
      for (std::size_t a = 0; a < 3; ++a) {
        Tally& row = t[kComX + a];
        // A component reported not observable is no claim: it is neither covered nor missing.
        if (e.com && !e.com->observable[a]) {
          continue;
        }
        tally(row, e.com ? e.com->value[a] : std::nullopt,
              e.com ? std::optional(e.com->std[a]) : std::nullopt, truth.com[a], 1.0, run,
              options.sigmas);
      }

      const auto& st = e.stiffness;
      switch (truth.stiffness.kind) {
        case sim::StiffnessKind::kRigid:
          ++report.rigid_runs;
          report.rigid_reported_rigid +=
              st && st->model == estimation::StiffnessModel::kRigid ? 1 : 0;
          break;
        case sim::StiffnessKind::kLinear:
          if (st && st->model == estimation::StiffnessModel::kLinear) {
            tally(t[kLinearK], st->k, st->std, truth.stiffness.k, truth.stiffness.k, run,
                  options.sigmas);
          } else {
            ++t[kLinearK].missing;  // rigid, power or null: the model itself is wrong
          }
          break;
        case sim::StiffnessKind::kPower: {
          const double n = truth.stiffness.n;
          const double secant_truth = std::pow(recognition::kReferenceForce, 1.0 - 1.0 / n) *
                                      std::pow(truth.stiffness.k, 1.0 / n);
          if (st && st->model == estimation::StiffnessModel::kPower && st->k && st->n && st->std &&
              st->n_std) {
            const auto secant = recognition::effective_stiffness(*st->k, *st->n, *st->std,
                                                                 *st->n_std, st->k_n_correlation);
            tally(t[kSecant], secant.value, secant.std, secant_truth, secant_truth, run,
                  options.sigmas);
            tally(t[kExponent], st->n, st->n_std, n, 1.0, run, options.sigmas);
          } else {
            ++t[kSecant].missing;
            ++t[kExponent].missing;
          }
          break;
        }
      }
      const auto& f = e.friction;
      tally(t[kMuS], f ? f->mu_s : std::nullopt, f ? f->mu_s_std : std::nullopt,
            truth.friction.mu_s, 1.0, run, options.sigmas);
      tally(t[kMuK], f ? f->mu_k : std::nullopt, f ? f->mu_k_std : std::nullopt,
            truth.friction.mu_k, 1.0, run, options.sigmas);
    }
  }
  return report;
}

std::string format_report(const CoverageReport& report, const CoverageOptions& options) {
  std::ostringstream out;
  char line[512];
  out << "Coverage: " << report.runs << " runs (" << options.seeds << " seeds from "
      << options.first_seed << " per object), |error| <= " << options.sigmas << " reported std\n\n";
  out << "| estimate | runs | within " << options.sigmas << " std | coverage | RMS error/std "
      << "| null |\n|---|--:|--:|--:|--:|--:|\n";
  for (const auto& t : report.tallies) {
    if (t.runs == 0 && t.missing == 0) {
      continue;
    }
    std::snprintf(line, sizeof line, "| %s | %d | %d | %.1f %% | %.2f | %d |\n", t.name.c_str(),
                  t.runs, t.covered, 100.0 * t.coverage(), t.rms_z(), t.missing);
    out << line;
  }
  out << "\nAccuracy (estimate - truth; mass and stiffness relative to the truth)\n\n"
      << "| estimate | mean abs error | worst abs error | worst run |\n|---|--:|--:|---|\n";
  for (const auto& t : report.tallies) {
    if (t.runs == 0) {
      continue;
    }
    const std::string unit = t.unit.empty() ? "" : " " + t.unit;
    std::snprintf(line, sizeof line, "| %s | %.4g%s | %.4g%s | %s |\n", t.name.c_str(),
                  t.scale * t.mean_abs_error(), unit.c_str(), t.scale * t.worst_abs_error,
                  unit.c_str(), t.worst_run.c_str());
    out << line;
  }
  out << "\nrigid objects reported rigid: " << report.rigid_reported_rigid << " of "
      << report.rigid_runs << "\n";
  out << "recordings that failed: " << report.failed.size() << "\n";
  for (const auto& f : report.failed) {
    out << "  " << f << "\n";
  }
  if (options.list_outside) {
    out << "runs outside " << options.sigmas << " std:\n";
    for (const auto& t : report.tallies) {
      for (const auto& o : t.outside) {
        out << "  " << t.name << ": " << o << "\n";
      }
    }
  }
  out << "estimate warnings (count, text up to its first ':'):\n";
  for (const auto& [text, count] : report.warnings) {
    out << "  " << count << "  " << text << "\n";
  }
  return out.str();
}

}  // namespace palpa::coverage
