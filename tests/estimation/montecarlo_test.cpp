// Monte-Carlo checks on synthetic data with known truth: every estimator's reported standard
// deviation agrees with the scatter it shows over many seeds (within a factor of 1.5), and its
// mean error is within the scatter.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "estimation/friction.hpp"
#include "estimation/mass_com.hpp"
#include "estimation/pad_model.hpp"
#include "estimation/stiffness.hpp"

namespace palpa::estimation {
namespace {

// Trials per check: 150 (50 in the ASan build, to stay under a minute); PALPA_MC_TRIALS=1000 for a
// closer look. The spread of a std estimated from n trials is about 1/√(2n): 6 % at 150, 10 % at
// 50, far inside the factor of 1.5 checked.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kDefaultTrials = 50;
#else
constexpr int kDefaultTrials = 150;
#endif
int trials() {
  static const int n = [] {
    const char* env = std::getenv("PALPA_MC_TRIALS");
    const int v = env != nullptr ? std::atoi(env) : 0;
    return v >= 20 ? v : kDefaultTrials;
  }();
  return n;
}

struct Scatter {
  std::vector<double> errors;
  std::vector<double> stds;
  void add(double error, double std) {
    errors.push_back(error);
    stds.push_back(std);
  }
  double observed() const {
    double mean = 0, sq = 0;
    for (double e : errors) {
      mean += e;
    }
    mean /= static_cast<double>(errors.size());
    for (double e : errors) {
      sq += (e - mean) * (e - mean);
    }
    return std::sqrt(sq / static_cast<double>(errors.size() - 1));
  }
  double mean_error() const {
    double mean = 0;
    for (double e : errors) {
      mean += e;
    }
    return mean / static_cast<double>(errors.size());
  }
  double reported() const {
    double sq = 0;
    for (double s : stds) {
      sq += s * s;
    }
    return std::sqrt(sq / static_cast<double>(stds.size()));
  }
  void expect_consistent(const char* what) const {
    const double ratio = reported() / observed();
    std::cout << what << ": " << errors.size() << " trials, reported std " << reported()
              << ", observed scatter " << observed() << ", ratio " << ratio << ", mean error "
              << mean_error() << "\n";
    EXPECT_GT(ratio, 1.0 / 1.5) << what << ": reported " << reported() << " observed "
                                << observed();
    EXPECT_LT(ratio, 1.5) << what << ": reported " << reported() << " observed " << observed();
    EXPECT_LT(std::abs(mean_error()),
              4.0 * observed() / std::sqrt(static_cast<double>(errors.size())))
        << what << ": biased by " << mean_error();
  }
};

Eigen::Vector3d rotated_gravity(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix().transpose() *
         Eigen::Vector3d(0, -9.81, 0);
}

TEST(EstimationMonteCarlo, MassAndComStdMatchScatter) {
  const double m = 0.28;
  const Eigen::Vector3d com(0.0064, 0.0035, 0.0016);
  const Eigen::Vector3d bias_f(0.1, -0.2, 0.05), bias_t(0.002, -0.001, 0.003);
  const double sf = 0.04, st = 6e-4;
  const int per_pose = 100;
  std::vector<Eigen::Vector3d> gravities{Eigen::Vector3d(0, -9.81, 0)};
  for (const auto& axis : {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ()}) {
    for (double s : {1.0, -1.0}) {
      gravities.push_back(rotated_gravity(axis, s * 40.0 * std::numbers::pi / 180.0));
    }
  }
  Scatter mass, cx, cy, cz;
  for (int seed = 0; seed < trials(); ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    std::normal_distribution<double> nf(0.0, sf), nt(0.0, st);
    std::vector<PoseSample> samples;
    for (std::size_t p = 0; p < gravities.size(); ++p) {
      const Eigen::Vector3d& g = gravities[p];
      for (int i = 0; i < per_pose; ++i) {
        PoseSample s;
        s.pose = static_cast<int>(p);
        s.gravity = g;
        s.wrench.head<3>() = m * g + bias_f + Eigen::Vector3d(nf(rng), nf(rng), nf(rng));
        s.wrench.tail<3>() = com.cross(m * g) + bias_t + Eigen::Vector3d(nt(rng), nt(rng), nt(rng));
        samples.push_back(s);
      }
    }
    auto fit = fit_mass_com(average_poses(samples), Method::kPalpa);
    ASSERT_TRUE(fit);
    mass.add(fit->mass - m, fit->mass_std);
    cx.add(fit->com.x() - com.x(), fit->com_std.x());
    cy.add(fit->com.y() - com.y(), fit->com_std.y());
    cz.add(fit->com.z() - com.z(), fit->com_std.z());
  }
  mass.expect_consistent("mass");
  cx.expect_consistent("com x");
  cy.expect_consistent("com y");
  cz.expect_consistent("com z");
}

// Closing steps on an object of stiffness k between pads f = k_pad Δ²; noise on every force sample.
std::vector<StepMean> squeeze_steps(std::mt19937_64& rng, double k_obj, double n_obj, double w0,
                                    double step, int steps, double noise) {
  const PadEstimate pad{"quadratic", 5.3e6, 2.0, std::nullopt, std::nullopt};
  std::normal_distribution<double> nf(0.0, noise);
  std::vector<StepMean> out;
  for (int i = 0; i < steps; ++i) {
    const double closing = 0.1e-3 + step * i;  // contact lies between the start and the first step
    // Solve closing = δ_obj(f) + δ_pad(f) for f by bisection.
    double lo = 0, hi = 100;
    for (int it = 0; it < 200; ++it) {
      const double f = 0.5 * (lo + hi);
      const double total = std::pow(f / k_obj, 1.0 / n_obj) + pad_compression(pad, f);
      (total > closing ? hi : lo) = f;
    }
    const double f = 0.5 * (lo + hi);
    StepMean s;
    s.width = w0 - closing;
    s.samples = 60;
    double sum = 0;
    for (std::size_t j = 0; j < s.samples; ++j) {
      sum += f + nf(rng);
    }
    s.force = sum / static_cast<double>(s.samples);
    s.force_var = noise * noise / static_cast<double>(s.samples);
    out.push_back(s);
  }
  return out;
}

// The synthetic steps follow §3.3's elastic contact alone, so the stiffness fits are told so
// (elastic_contact(); stiffness_contact_test.cpp covers the contact's hysteresis and creep).
// The estimator is given the pad model as calibrated: off the true one by its stated std (1 %),
// which shifts every step's pad share alike. First the pad as exact (std 0), then with its error.
PadEstimate calibrated_pad(std::mt19937_64& rng, double rel_std) {
  std::normal_distribution<double> err(0.0, rel_std);
  const double k = 5.3e6 * (1.0 + err(rng));
  return PadEstimate{"quadratic", k, 2.0, rel_std * k, std::nullopt};
}

TEST(EstimationMonteCarlo, LinearStiffnessStdMatchesScatter) {
  for (double pad_rel_std : {0.0, 0.01}) {
    SCOPED_TRACE("pad std " + std::to_string(pad_rel_std));
    std::cout << "pad calibrated to " << pad_rel_std * 100 << " %\n";
    Scatter k;
    for (int seed = 0; seed < trials(); ++seed) {
      std::mt19937_64 rng(static_cast<std::uint64_t>(seed) + 1000);
      const auto steps = squeeze_steps(rng, 3418.0, 1.0, 0.07, 0.3e-3, 11, 0.03);
      auto fit = fit_stiffness(steps, calibrated_pad(rng, pad_rel_std), Method::kPalpa,
                               std::nullopt, elastic_contact());
      ASSERT_TRUE(fit) << fit.error().message;
      ASSERT_EQ(fit->estimate.model, StiffnessModel::kLinear);
      k.add(*fit->estimate.k - 3418.0, *fit->estimate.std);
    }
    k.expect_consistent("k");
  }
}

TEST(EstimationMonteCarlo, PowerLawObjectIsRecognisedWithHonestExponent) {
  for (double pad_rel_std : {0.0, 0.01}) {
    SCOPED_TRACE("pad std " + std::to_string(pad_rel_std));
    std::cout << "pad calibrated to " << pad_rel_std * 100 << " %\n";
    Scatter n;
    for (int seed = 0; seed < trials() / 2; ++seed) {
      std::mt19937_64 rng(static_cast<std::uint64_t>(seed) + 2000);
      const auto steps = squeeze_steps(rng, 2e5, 1.5, 0.1, 0.24e-3, 11, 0.03);
      auto fit = fit_stiffness(steps, calibrated_pad(rng, pad_rel_std), Method::kPalpa,
                               std::nullopt, elastic_contact());
      ASSERT_TRUE(fit) << fit.error().message;
      ASSERT_EQ(fit->estimate.model, StiffnessModel::kPower);
      n.add(*fit->estimate.n - 1.5, *fit->estimate.n_std);
    }
    n.expect_consistent("n");
  }
}

TEST(EstimationMonteCarlo, PadModelStdMatchesScatter) {
  Scatter k;
  const double k_pad = 5.3e6, w0 = 0.05;
  for (int seed = 0; seed < trials(); ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed) + 3000);
    std::normal_distribution<double> nf(0.0, 0.03);
    std::vector<StepMean> steps;
    for (int i = 0; i < 10; ++i) {
      const double d = 0.2e-3 + 0.12e-3 * i;
      StepMean s;
      s.width = w0 - d;
      s.samples = 60;
      s.force = k_pad * d * d + nf(rng) / std::sqrt(60.0);
      s.force_var = 0.03 * 0.03 / 60.0;
      steps.push_back(s);
    }
    auto fit = fit_pad_model(steps, Method::kPalpa, std::nullopt);
    ASSERT_TRUE(fit) << fit.error().message;
    ASSERT_TRUE(fit->pad.std);
    k.add(fit->pad.k - k_pad, *fit->pad.std);
  }
  k.expect_consistent("k_pad");
}

// A slide: hold, stick ramp at speed v until μ_s F_n, slip at μ_k F_n + σv per finger, stop, hold.
// `softening` > 0 makes the stick ramp non-linear: the pads' shear force grows as
// μ_s F_n (1 − e^(−a u)) / (1 − e^(−a)) with u the share of the break-away displacement (a =
// softening: a pad that yields as it shears; at a = 2 its stiffness at break-away is a third of
// the mean).
std::vector<SlideSample> slide(std::mt19937_64& rng, double mu_s, double mu_k, double sigma,
                               double fn, const std::vector<double>& speeds, double noise,
                               double drift, double t0, double softening = 0.0) {
  std::normal_distribution<double> nf(0.0, noise);
  std::uniform_real_distribution<double> phase(0.0, 0.01);
  const double kt = 2000.0;  // N/m stick stiffness of the pair
  const double dt = 0.01;
  // The offsets' slow drift (physics.md §2): a random walk of `drift` N/√min per finger and axis,
  // from the free-air tare at t = 0; the pair sums two fingers.
  std::normal_distribution<double> walk(0.0, drift * std::sqrt(2.0 * dt / 60.0));
  // The walk up to the slide's start, t0 after the tare.
  std::normal_distribution<double> walked(0.0, drift * std::sqrt(2.0 * t0 / 60.0));
  Eigen::Vector3d offset(walked(rng), walked(rng), walked(rng));
  double t = t0 + phase(rng);
  std::vector<SlideSample> out;
  double level = 0.0;  // current tangential force along +y
  auto push = [&](int step, double ft, double v, bool after_stop) {
    offset += Eigen::Vector3d(walk(rng), walk(rng), walk(rng));
    SlideSample s;
    s.t = t;
    s.step = step;
    s.tangential = Eigen::Vector2d(nf(rng) + offset.x(), ft + nf(rng) + offset.y());
    s.normal = fn + nf(rng) + offset.z();
    s.velocity = Eigen::Vector2d(0.0, v);
    s.after_stop = after_stop;
    out.push_back(s);
    t += dt;
  };
  for (int i = 0; i < 100; ++i) {
    push(0, 0.0, 0.0, false);
  }
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    const int step = static_cast<int>(k);
    const double dir = k % 2 == 0 ? -1.0 : 1.0;  // fingers move −y, then +y
    const double v = dir * speeds[k];
    bool slipping = false;
    // The motion starts at a random instant within a sampling interval (the arm's clock does not
    // know the sensors'), so break-away falls anywhere between two samples.
    const double start_phase = phase(rng) / 0.01;
    double x = std::abs(level) / kt;  // stick displacement, from the level the last step left
    const double x_break = mu_s * fn / kt;
    for (int i = 0; i < 250; ++i) {
      if (!slipping) {
        x += speeds[k] * dt * (i == 0 ? start_phase : 1.0);
        const double u = x / x_break;
        level = -dir * (softening > 0.0 ? mu_s * fn * (1.0 - std::exp(-softening * u)) /
                                              (1.0 - std::exp(-softening))
                                        : kt * x);
        if (x >= x_break) {
          slipping = true;
        }
      }
      const double ft = slipping ? -dir * (mu_k * fn + 2.0 * sigma * speeds[k]) : level;
      push(step, ft, v, false);
    }
    level = -dir * mu_k * fn;
    for (int i = 0; i < 150; ++i) {
      push(step, level, 0.0, true);
    }
  }
  return out;
}

// White noise alone, then with the offsets drifting (at three times physics.md §2's rate, the
// slide a minute after the free-air tare, as in a whole exploration): the drift must show in
// the spreads, not only the scatter.
TEST(EstimationMonteCarlo, FrictionStdMatchesScatter) {
  for (const auto& [drift, t0] : {std::pair{0.0, 0.0}, std::pair{0.03, 60.0}}) {
    SCOPED_TRACE("drift " + std::to_string(drift) +
                 " N/sqrt(min), slide at t = " + std::to_string(t0) + " s");
    std::cout << "drift " << drift << " N/sqrt(min), slide at t = " << t0 << " s\n";
    Scatter mu_s, mu_k, sigma;
    for (int seed = 0; seed < trials(); ++seed) {
      std::mt19937_64 rng(static_cast<std::uint64_t>(seed) + 4000);
      const auto samples = slide(rng, 0.82, 0.66, 0.4, 8.2, {0.0029, 0.0137}, 0.045, drift, t0);
      FrictionOptions o;
      o.drift_force = drift;
      auto f = estimate_friction(samples, Method::kPalpa, o);
      ASSERT_TRUE(f) << f.error().message;
      ASSERT_TRUE(f->mu_s && f->mu_s_std && f->mu_k && f->mu_k_std && f->sigma && f->sigma_std);
      mu_s.add(*f->mu_s - 0.82, *f->mu_s_std);
      mu_k.add(*f->mu_k - 0.66, *f->mu_k_std);
      sigma.add(*f->sigma - 0.4, *f->sigma_std);
    }
    mu_s.expect_consistent("mu_s");
    mu_k.expect_consistent("mu_k");
    sigma.expect_consistent("sigma");
  }
}

// A stick ramp that is not straight (the pads yield as they shear) with the offsets drifting: the
// break-away is still found where the ratio changes regime, without bias, and its spread matches
// the scatter. (The earlier line fit over the whole ramp, extended while the samples stayed on it,
// put μ_s 0.064 high with a spread 1.6 times the scatter.)
TEST(EstimationMonteCarlo, MuSFromASofteningStickRampWithDrift) {
  Scatter mu_s;
  for (int seed = 0; seed < trials(); ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed) + 12000);
    const auto samples = slide(rng, 0.82, 0.66, 0.4, 8.2, {0.0029, 0.0137}, 0.045, 0.03, 60.0, 2.0);
    FrictionOptions o;
    o.drift_force = 0.03;
    auto f = estimate_friction(samples, Method::kPalpa, o);
    ASSERT_TRUE(f) << f.error().message;
    ASSERT_TRUE(f->mu_s && f->mu_s_std);
    mu_s.add(*f->mu_s - 0.82, *f->mu_s_std);
  }
  mu_s.expect_consistent("mu_s, softening ramp and drift");
}

// A motion that falters after the break-away (the arm held for a moment) re-sticks the sliding
// contact: the force rises again from the sliding level, here to a peak above the first one. μ_s is
// the break-away from rest, not that later peak with its short ramp.
TEST(EstimationMonteCarlo, AReStickAfterTheBreakAwayIsNotTakenForIt) {
  Scatter mu_s;
  for (int seed = 0; seed < std::min(trials(), 200); ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed) + 9000);
    auto samples = slide(rng, 0.82, 0.66, 0.4, 8.2, {0.0029, 0.0137}, 0.045, 0.0, 0.0);
    // The first sample of step 0 at the sliding level: the break-away just happened.
    std::size_t broke = 0;
    for (std::size_t i = 1; i < samples.size(); ++i) {
      if (samples[i].step == 0 && samples[i].tangential.y() < samples[i - 1].tangential.y() - 0.6) {
        broke = i;
        break;
      }
    }
    ASSERT_GT(broke, 0u);
    // 0.6 s later: a re-stick ramp from 0.66 up to 0.86 over 8 samples, then sliding again.
    const std::size_t restick = broke + 60;
    for (std::size_t k = 0; k < 8; ++k) {
      samples[restick + k].tangential.y() += (0.86 - 0.66) * 8.2 * static_cast<double>(k + 1) / 8.0;
    }
    auto f = estimate_friction(samples, Method::kPalpa, FrictionOptions{});
    ASSERT_TRUE(f) << f.error().message;
    ASSERT_TRUE(f->mu_s && f->mu_s_std);
    mu_s.add(*f->mu_s - 0.82, *f->mu_s_std);
  }
  mu_s.expect_consistent("mu_s with a re-stick");
}

// No break-away to be seen: μ_s is null with a warning that says why, never a value without a
// spread (the old fallback reported the ratio's peak with an infinite variance); μ_k stays.
TEST(EstimationFriction, NoBreakAwayGivesNoMuSAndSaysWhy) {
  struct Case {
    const char* what;
    double mu_s, mu_k;
    std::vector<double> speeds;
    const char* reason;
  };
  // μ_s = μ_k: the sliding level (with its viscous share) is above the stick ramp's top, the ratio
  // never falls. At 0.11 m/s the stick ramp is three samples long, too short to fit.
  for (const auto& c :
       {Case{"no drop", 0.66, 0.66, {0.0029, 0.0137}, "never fell"},
        Case{"three-sample ramp", 0.82, 0.4, {0.112, 0.13}, "samples on the stick ramp"}}) {
    SCOPED_TRACE(c.what);
    std::mt19937_64 rng(77);
    const auto samples = slide(rng, c.mu_s, c.mu_k, 0.4, 8.2, c.speeds, 0.045, 0.0, 0.0);
    std::vector<std::string> warnings;
    auto f = estimate_friction(samples, Method::kPalpa, FrictionOptions{}, &warnings);
    ASSERT_TRUE(f) << f.error().message;
    EXPECT_FALSE(f->mu_s);
    EXPECT_FALSE(f->mu_s_std);
    EXPECT_TRUE(f->mu_k && f->mu_k_std);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("mu_s: no break-away"), std::string::npos) << warnings[0];
    EXPECT_NE(warnings[0].find(c.reason), std::string::npos) << warnings[0];
  }
}

TEST(EstimationMonteCarlo, ThesisFrictionReadsTheKineticLevel) {
  std::mt19937_64 rng(5);
  const auto samples = slide(rng, 0.82, 0.66, 0.4, 8.2, {0.0029, 0.0137}, 0.045, 0.0, 0.0);
  auto f = estimate_friction(samples, Method::kThesis);
  ASSERT_TRUE(f);
  // The thesis calls the post-stop reading μ_s; by the model it is μ_k (physics.md §3.4).
  EXPECT_NEAR(*f->mu_s, 0.66, 0.01);
  EXPECT_FALSE(f->mu_k);
}

}  // namespace
}  // namespace palpa::estimation
