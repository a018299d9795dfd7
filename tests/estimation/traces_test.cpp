// Accuracy on the shipped simulator traces against their truth files (issue 3's bounds), and the
// thesis baseline on the thesis-pose traces (its own poses, pose_set.hpp) for comparison.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "estimation/estimate_trace.hpp"
#include "estimation/frames.hpp"
#include "estimation/mass_com.hpp"
#include "estimation/pose_set.hpp"
#include "estimation/recognition/from_estimate.hpp"
#include "estimation/stiffness.hpp"
#include "estimation/trace.hpp"

namespace palpa::estimation {
namespace {

namespace fs = std::filesystem;

// The ASan build reads the text ~30 times slower: there the 28 repeated-trial traces of
// recognition/ (the same objects again, the same code paths) are left to the release build.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kWithRecognitionTrials = false;
#else
constexpr bool kWithRecognitionTrials = true;
#endif

std::vector<fs::path> traces_with_truth() {
  std::vector<fs::path> out;
  const fs::path root = fs::path(PALPA_TEST_DATA_DIR) / "traces";
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!kWithRecognitionTrials && entry.path().parent_path().filename() == "recognition") {
      continue;
    }
    const std::string name = entry.path().filename().string();
    if (name.size() > 6 && name.ends_with(".jsonl")) {
      fs::path truth = entry.path();
      truth.replace_extension(".truth.json");
      if (fs::exists(truth)) {
        out.push_back(entry.path());
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

nlohmann::json truth_of(const fs::path& trace) {
  fs::path truth = trace;
  truth.replace_extension(".truth.json");
  std::ifstream in(truth);
  return nlohmann::json::parse(in);
}

// Each trace is read and estimated once per method for all the tests (the ASan build is slow).
Estimate run(const fs::path& path, Method method) {
  static std::map<std::pair<std::string, Method>, Estimate> estimates;
  const auto key = std::make_pair(path.string(), method);
  if (const auto it = estimates.find(key); it != estimates.end()) {
    return it->second;
  }
  static std::map<std::string, Trace> traces;
  auto it = traces.find(path.string());
  if (it == traces.end()) {
    std::ifstream in(path);
    auto trace = read_trace(in);
    EXPECT_TRUE(trace) << path << ": " << trace.error().message;
    if (!trace) {
      return {};
    }
    it = traces.emplace(path.string(), std::move(*trace)).first;
  }
  EstimationOptions o;
  o.method = method;
  return estimates.emplace(key, estimate_trace(it->second, path.string(), o)).first->second;
}

double secant_truth(const nlohmann::json& s, double f) {
  const double k = s["k"].get<double>();
  const double n = s["n"].get<double>();
  return f / std::pow(f / k, 1.0 / n);
}

// μ_s and μ_k on these traces: largest errors 0.0102 (μ_s) and 0.0027 (μ_k) over the 48, mean
// 0.004 and 0.001 (the figures PalpaFrictionSigmaAndExponentAgainstTruth prints); the bounds leave
// about 50 % (μ_s) and 85 % (μ_k) margin over the largest. They were 0.03.
constexpr double kMuSTolerance = 0.015;
constexpr double kMuKTolerance = 0.005;

TEST(EstimationTraces, PalpaMeetsTheAccuracyBoundsOnEveryTrace) {
  const auto paths = traces_with_truth();
  ASSERT_GE(paths.size(), kWithRecognitionTrials ? 48u : 20u)
      << "test data missing under " << PALPA_TEST_DATA_DIR;
  for (const auto& path : paths) {
    SCOPED_TRACE(path.filename().string());
    const auto truth = truth_of(path);
    const Estimate e = run(path, Method::kPalpa);
    const auto& crb = truth["crb_rotate"];
    // Mass within 1 %, or 3 Cramér–Rao bounds where that is larger.
    ASSERT_TRUE(e.mass);
    const double m = truth["mass"].get<double>();
    EXPECT_NEAR(e.mass->value, m, std::max(0.01 * m, 3.0 * crb["mass_std"].get<double>()));
    // COM within 2 mm or 3 CRB; not observable where the CRB exceeds 5 mm.
    ASSERT_TRUE(e.com);
    for (std::size_t i = 0; i < 3; ++i) {
      const double bound = crb["com_std"][i].get<double>();
      const double c = truth["com"][i].get<double>();
      if (bound > 0.005) {
        EXPECT_FALSE(e.com->observable[i]) << "component " << i;
        EXPECT_FALSE(e.com->value[i]) << "component " << i;
      } else {
        ASSERT_TRUE(e.com->value[i]) << "component " << i;
        EXPECT_NEAR(*e.com->value[i], c, std::max(0.002, 3.0 * bound)) << "component " << i;
      }
    }
    // Stiffness within 3 % (secant at 5 N for power-law objects); rigid reported rigid.
    ASSERT_TRUE(e.stiffness);
    const auto& ts = truth["stiffness"];
    const std::string model = ts["model"].get<std::string>();
    if (model == "rigid") {
      EXPECT_EQ(e.stiffness->model, StiffnessModel::kRigid);
    } else if (model == "linear") {
      ASSERT_EQ(e.stiffness->model, StiffnessModel::kLinear);
      EXPECT_NEAR(*e.stiffness->k, ts["k"].get<double>(), 0.03 * ts["k"].get<double>());
    } else {
      ASSERT_EQ(e.stiffness->model, StiffnessModel::kPower);
      const double expected = secant_truth(ts, 5.0);
      EXPECT_NEAR(*secant_stiffness(*e.stiffness, 5.0), expected, 0.03 * expected);
    }
    ASSERT_TRUE(e.friction);
    ASSERT_TRUE(e.friction->mu_s);
    ASSERT_TRUE(e.friction->mu_k);
    EXPECT_NEAR(*e.friction->mu_s, truth["mu_s"].get<double>(), kMuSTolerance);
    EXPECT_NEAR(*e.friction->mu_k, truth["mu_k"].get<double>(), kMuKTolerance);
    // The trace's own pad calibration recovers the true pad.
    if (!truth["header_pad"].is_object()) {
      ASSERT_TRUE(e.pad);
      const double k_pad = truth["pad"]["k"].get<double>();
      EXPECT_NEAR(e.pad->k, k_pad, 0.03 * k_pad);
    }
  }
}

// The largest error and RMS of error/std of one quantity over the traces, printed for the report.
struct ErrorSummary {
  std::string name;
  double max_error = 0.0;
  double sum_z2 = 0.0;
  int n = 0;
  int within_2sd = 0;
  void add(double error, double std) {
    max_error = std::max(max_error, std::abs(error));
    sum_z2 += error * error / (std * std);
    within_2sd += std::abs(error) <= 2.0 * std ? 1 : 0;
    ++n;
  }
  void print() const {
    std::cout << name << ": " << n << " traces, max |error| " << max_error << ", RMS error/std "
              << std::sqrt(sum_z2 / std::max(n, 1)) << ", within 2 std " << within_2sd << "\n";
  }
};

// The reported spreads are honest on the simulator's traces too, where the noise is not white
// (offset drift, crosstalk, a header pad model off the true one): every error within 4 of its
// reported standard deviations.
TEST(EstimationTraces, PalpaErrorsAreWithinTheirReportedSpread) {
  ErrorSummary mass{"mass"};
  std::array<ErrorSummary, 3> com{ErrorSummary{"com x"}, ErrorSummary{"com y"},
                                  ErrorSummary{"com z"}};
  for (const auto& path : traces_with_truth()) {
    SCOPED_TRACE(path.filename().string());
    const auto truth = truth_of(path);
    const Estimate e = run(path, Method::kPalpa);
    ASSERT_TRUE(e.mass && e.com && e.stiffness && e.friction);
    EXPECT_LT(std::abs(e.mass->value - truth["mass"].get<double>()), 4.0 * e.mass->std);
    mass.add(e.mass->value - truth["mass"].get<double>(), e.mass->std);
    for (std::size_t i = 0; i < 3; ++i) {
      if (!e.com->value[i]) {
        continue;
      }
      com[i].add(*e.com->value[i] - truth["com"][i].get<double>(), e.com->std[i]);
      EXPECT_LT(std::abs(*e.com->value[i] - truth["com"][i].get<double>()), 4.0 * e.com->std[i])
          << "component " << i;
    }
    if (e.stiffness->model == StiffnessModel::kLinear && truth["stiffness"]["model"] == "linear") {
      ASSERT_TRUE(e.stiffness->std);
      EXPECT_LT(std::abs(*e.stiffness->k - truth["stiffness"]["k"].get<double>()),
                4.0 * *e.stiffness->std);
    }
    ASSERT_TRUE(e.friction->mu_s && e.friction->mu_s_std && e.friction->mu_k &&
                e.friction->mu_k_std);
    EXPECT_LT(std::abs(*e.friction->mu_s - truth["mu_s"].get<double>()),
              4.0 * *e.friction->mu_s_std);
    EXPECT_LT(std::abs(*e.friction->mu_k - truth["mu_k"].get<double>()),
              4.0 * *e.friction->mu_k_std);
  }
  mass.print();
  for (const auto& c : com) {
    c.print();
  }
}

// σ (the viscous coefficient) and a power-law object's exponent against the truth, each within 4
// of its reported stds, and within the bounds below (largest errors on these traces: σ 0.58 N·s/m,
// RMS error/std 1.03; n 0.0051 on the 2 power-law objects, RMS error/std 0.96).
TEST(EstimationTraces, PalpaFrictionSigmaAndExponentAgainstTruth) {
  ErrorSummary mu_s{"mu_s"}, mu_k{"mu_k"}, sigma{"sigma"}, exponent{"power-law n"};
  ErrorSummary secant_summary{"power-law secant at 5 N (relative)"};
  for (const auto& path : traces_with_truth()) {
    SCOPED_TRACE(path.filename().string());
    const auto truth = truth_of(path);
    const Estimate e = run(path, Method::kPalpa);
    ASSERT_TRUE(e.friction && e.stiffness);
    const auto& f = *e.friction;
    ASSERT_TRUE(f.mu_s && f.mu_s_std && f.mu_k && f.mu_k_std);
    mu_s.add(*f.mu_s - truth["mu_s"].get<double>(), *f.mu_s_std);
    mu_k.add(*f.mu_k - truth["mu_k"].get<double>(), *f.mu_k_std);
    ASSERT_TRUE(f.sigma && f.sigma_std);
    const double sigma_error = *f.sigma - truth["sigma"].get<double>();
    EXPECT_LT(std::abs(sigma_error), 4.0 * *f.sigma_std);
    EXPECT_LT(std::abs(sigma_error), 0.8);
    sigma.add(sigma_error, *f.sigma_std);
    if (truth["stiffness"]["model"] == "power" && e.stiffness->model == StiffnessModel::kPower) {
      ASSERT_TRUE(e.stiffness->n && e.stiffness->n_std);
      const double n_error = *e.stiffness->n - truth["stiffness"]["n"].get<double>();
      EXPECT_LT(std::abs(n_error), 4.0 * *e.stiffness->n_std);
      EXPECT_LT(std::abs(n_error), 0.01);
      exponent.add(n_error, *e.stiffness->n_std);
      // The secant stiffness at the reference force, with the spread recognition uses (k's and
      // n's with their correlation).
      ASSERT_TRUE(e.stiffness->k_n_correlation);
      const auto secant = recognition::features_from(e).stiffness;
      ASSERT_TRUE(secant);
      const double expected = secant_truth(truth["stiffness"], recognition::kReferenceForce);
      EXPECT_LT(std::abs(secant->value - expected), 4.0 * secant->std);
      secant_summary.add((secant->value - expected) / expected, secant->std / expected);
    }
  }
  EXPECT_GT(exponent.n, 0) << "no power-law object among the traces";
  for (const auto* s : {&mu_s, &mu_k, &sigma, &exponent, &secant_summary}) {
    s->print();
  }
}

// On traces of palpa's own model every fit converges, every break-away is found and every spread
// is propagated: none of the estimators' failure warnings appears.
TEST(EstimationTraces, NoEstimatorFailsOnTheSimulatorTraces) {
  for (const auto& path : traces_with_truth()) {
    SCOPED_TRACE(path.filename().string());
    for (const auto& w : run(path, Method::kPalpa).warnings) {
      for (const char* failure :
           {"did not converge", "fit failed", "no break-away", "could not be propagated"}) {
        EXPECT_EQ(w.find(failure), std::string::npos) << w;
      }
    }
  }
}

// The crosstalk slopes from the squeeze are estimates: their spread widens the mass and COM spreads
// beyond what the rotate fit alone reports (with the slopes taken as exact).
TEST(EstimationTraces, CrosstalkSpreadReachesMassAndCom) {
  const fs::path path = fs::path(PALPA_TEST_DATA_DIR) / "traces/box_1.palpa.s106.jsonl";
  std::ifstream in(path);
  auto trace = read_trace(in);
  ASSERT_TRUE(trace) << trace.error().message;
  auto correction = free_air_tare(*trace);
  ASSERT_TRUE(correction);
  ASSERT_TRUE(calibrate_crosstalk(*trace, *correction));
  const auto poses = rotate_pose_means(*trace, *correction);
  ASSERT_TRUE(poses);
  const auto fit = fit_mass_com(*poses, Method::kPalpa);
  ASSERT_TRUE(fit);
  const Estimate e = run(path, Method::kPalpa);
  ASSERT_TRUE(e.mass && e.com);
  EXPECT_DOUBLE_EQ(e.mass->value, fit->mass);
  EXPECT_GT(e.mass->std, fit->mass_std * (1.0 + 1e-6));
  double widened = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GE(e.com->std[i], fit->com_std(static_cast<Eigen::Index>(i)));
    widened = std::max(widened, e.com->std[i] / fit->com_std(static_cast<Eigen::Index>(i)));
  }
  EXPECT_GT(widened, 1.0 + 1e-6);
  std::cout << "box_1: mass std " << fit->mass_std << " -> " << e.mass->std
            << ", largest COM std ratio " << widened << "\n";
}

// The thesis baseline only where it is the thesis's: on the thesis-pose explorations (0–10° about
// one axis, pose_set.hpp), palpa on the same traces. On palpa's poses the thesis method is not
// compared (and says so in a warning).
TEST(EstimationTraces, PalpaBeatsTheThesisBaselineOnTheThesisPoses) {
  double palpa_mass = 0, thesis_mass = 0, palpa_mu_s = 0, thesis_mu_s = 0;
  double palpa_k = 0, thesis_k = 0;
  int n = 0, n_k = 0, palpa_poses = 0;
  auto warns_poses = [](const Estimate& e) {
    return std::any_of(e.warnings.begin(), e.warnings.end(), [](const std::string& w) {
      return w.find("the rotate poses are not the thesis's") != std::string::npos;
    });
  };
  for (const auto& path : traces_with_truth()) {
    if (path.parent_path().filename() == "recognition") {
      continue;
    }
    std::ifstream in(path);
    auto trace = read_trace(in);
    ASSERT_TRUE(trace) << path;
    if (pose_set_of(*trace) != PoseSet::kThesis) {
      ++palpa_poses;
      EXPECT_TRUE(warns_poses(run(path, Method::kThesis))) << path;
      EXPECT_FALSE(warns_poses(run(path, Method::kPalpa))) << path;
      continue;
    }
    const auto truth = truth_of(path);
    EXPECT_EQ(truth["pose_set"], "thesis") << path;
    const Estimate p = run(path, Method::kPalpa);
    const Estimate t = run(path, Method::kThesis);
    EXPECT_FALSE(warns_poses(t)) << path;
    ASSERT_TRUE(p.mass && t.mass && p.friction && t.friction) << path;
    const double m = truth["mass"].get<double>();
    palpa_mass += std::abs(p.mass->value - m) / m;
    thesis_mass += std::abs(t.mass->value - m) / m;
    palpa_mu_s += std::abs(*p.friction->mu_s - truth["mu_s"].get<double>());
    thesis_mu_s += std::abs(*t.friction->mu_s - truth["mu_s"].get<double>());
    ++n;
    if (truth["stiffness"]["model"] == "linear") {
      const double k = truth["stiffness"]["k"].get<double>();
      ASSERT_TRUE(p.stiffness && t.stiffness && p.stiffness->k && t.stiffness->k) << path;
      palpa_k += std::abs(*p.stiffness->k - k) / k;
      thesis_k += std::abs(*t.stiffness->k - k) / k;
      ++n_k;
    }
  }
  // The shared data: resin_block, denkmit_m and denkmit_er with the thesis's poses, 17 with
  // palpa's.
  EXPECT_EQ(n, 3);
  EXPECT_EQ(n_k, 2);
  EXPECT_EQ(palpa_poses, 17);
  std::cout << "thesis-pose traces: mean |mass error| palpa " << 100 * palpa_mass / n
            << " %, thesis " << 100 * thesis_mass / n << " %; |mu_s error| palpa " << palpa_mu_s / n
            << ", thesis " << thesis_mu_s / n << "; |k error| palpa " << 100 * palpa_k / n_k
            << " %, thesis " << 100 * thesis_k / n_k << " %\n";
  EXPECT_LT(palpa_mass * 5, thesis_mass);
  EXPECT_LT(palpa_mu_s * 5, thesis_mu_s);
  EXPECT_LT(palpa_k * 5, thesis_k);
}

TEST(EstimationTraces, ThesisPoseTracesReportReasons) {
  const Estimate e =
      run(fs::path(PALPA_TEST_DATA_DIR) / "traces/denkmit_m.thesis.s202.jsonl", Method::kPalpa);
  ASSERT_TRUE(e.com);
  EXPECT_FALSE(e.com->observable[2]);
  EXPECT_GT(*e.condition_number, 100.0);
  bool warned = false;
  for (const auto& w : e.warnings) {
    warned = warned || w.find("com z") != std::string::npos;
  }
  EXPECT_TRUE(warned);
}

}  // namespace
}  // namespace palpa::estimation
