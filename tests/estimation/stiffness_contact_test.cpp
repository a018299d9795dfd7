// The contact's hysteresis and creep taken out of the squeeze (StiffnessOptions, issue 19 item 2):
// steps simulated with a Dahl loop and a standard linear solid at 1 ms, independently of
// elastic_step_forces' closed forms, then fitted with and without taking them out.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include "estimation/pad_model.hpp"
#include "estimation/stiffness.hpp"

namespace palpa::estimation {
namespace {

const PadEstimate kPad{"quadratic", 5.3e6, 2.0, std::nullopt, std::nullopt};

struct Object {
  double k;
  double n;
};

// Elastic grip force at `closing` past first touch: δ_obj(f) + δ_pad(f) = closing, by bisection.
double elastic_force(const Object& o, double closing) {
  if (closing <= 0.0) {
    return 0.0;
  }
  double lo = 0.0, hi = 100.0;
  for (int i = 0; i < 200; ++i) {
    const double f = 0.5 * (lo + hi);
    (std::pow(f / o.k, 1.0 / o.n) + pad_compression(kPad, f) > closing ? hi : lo) = f;
  }
  return 0.5 * (lo + hi);
}

struct Contact {
  double hysteresis = 0.005;
  double width = 50e-6;
  double creep = 0.005;
  double creep_time = 3.0;
};

// Position steps from first touch at w0: each one a 0.2 s move, then a 0.6 s hold whose last
// 0.4 s is averaged; 30 mN of noise on every sample.
std::vector<StepMean> squeeze(const Object& o, const Contact& c, double step, int steps) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.03);
  constexpr double kW0 = 0.07, kDt = 1e-3, kMove = 0.2, kHold = 0.6, kWindow = 0.4;
  std::vector<StepMean> out;
  double t = 0.0, closing = 0.0, branch = 0.0, relaxed = 0.0;
  for (int i = 0; i < steps; ++i) {
    const double from = closing, to = 0.1e-3 + step * i;
    StepMean s;
    s.step_begin = t;
    s.window_begin = t + kMove + kHold - kWindow;
    double sum = 0.0;
    const int ticks = static_cast<int>(std::lround((kMove + kHold) / kDt));
    for (int tick = 0; tick < ticks; ++tick) {
      const double local = tick * kDt;
      const double next = from + (to - from) * std::min(1.0, local / kMove);
      const double d = next - closing;
      closing = next;
      if (d != 0.0) {
        branch += std::abs(d) / c.width * ((d > 0.0 ? 1.0 : -1.0) - branch);
      }
      const double elastic = elastic_force(o, closing);
      relaxed += (c.creep * elastic - relaxed) * kDt / c.creep_time;
      if (t + local >= s.window_begin) {
        sum += elastic * (1.0 + c.hysteresis * branch) - relaxed + noise(rng);
        ++s.samples;
      }
      s.window_end = t + local;
    }
    t += kMove + kHold;
    s.width = kW0 - closing;
    s.force = sum / static_cast<double>(s.samples);
    s.force_var = 0.03 * 0.03 / static_cast<double>(s.samples);
    out.push_back(s);
  }
  return out;
}

// Fits of one object's squeeze, all with the same noise: on an elastic contact (the reference),
// and on one with hysteresis and creep, taken out (the defaults) and taken for elastic.
struct Fits {
  StiffnessEstimate reference, taken_out, as_elastic;
};

Fits fits(const Object& o, double step, StiffnessModel model) {
  const Contact elastic{0.0, 50e-6, 0.0, 3.0};
  const auto reference = fit_stiffness(squeeze(o, elastic, step, 11), kPad, Method::kPalpa,
                                       std::nullopt, elastic_contact());
  const auto steps = squeeze(o, Contact{}, step, 11);
  const auto taken_out = fit_stiffness(steps, kPad, Method::kPalpa, std::nullopt);
  const auto as_elastic =
      fit_stiffness(steps, kPad, Method::kPalpa, std::nullopt, elastic_contact());
  EXPECT_TRUE(reference && taken_out && as_elastic);
  if (!reference || !taken_out || !as_elastic) {
    return {};
  }
  EXPECT_EQ(reference->estimate.model, model);
  EXPECT_EQ(taken_out->estimate.model, model);
  EXPECT_EQ(as_elastic->estimate.model, model);
  EXPECT_TRUE(taken_out->warnings.empty());
  return {reference->estimate, taken_out->estimate, as_elastic->estimate};
}

TEST(StiffnessContact, LinearObjectKIsTheElasticOne) {
  const Fits f = fits(Object{3418.0, 1.0}, 0.3e-3, StiffnessModel::kLinear);
  ASSERT_TRUE(f.reference.k && f.taken_out.k && f.as_elastic.k);
  const double error = *f.taken_out.k / *f.reference.k - 1.0;
  const double bias = *f.as_elastic.k / *f.reference.k - 1.0;
  std::cout << "k against the elastic contact's: taken out " << error * 100 << " %, as elastic "
            << bias * 100 << " %\n";
  // The loop's loading branch, less what the holds relaxed, reads stiffer than the elastic curve.
  EXPECT_GT(bias, 0.001);
  EXPECT_LT(std::abs(error), 0.2 * bias);
  EXPECT_LT(std::abs(*f.taken_out.k - 3418.0), 2.0 * *f.taken_out.std);
  // The correction's own uncertainty (sizes known within ±50 %) widens the spread.
  EXPECT_GT(*f.taken_out.std, *f.as_elastic.std);
}

TEST(StiffnessContact, PowerLawExponentIsTheElasticOne) {
  const Fits f = fits(Object{2e5, 1.5}, 0.24e-3, StiffnessModel::kPower);
  ASSERT_TRUE(f.reference.n && f.taken_out.n && f.as_elastic.n && f.taken_out.n_std);
  const double error = *f.taken_out.n - *f.reference.n;
  const double bias = *f.as_elastic.n - *f.reference.n;
  std::cout << "n against the elastic contact's: taken out " << error << ", as elastic " << bias
            << "\n";
  // Creep grows through the squeeze, so the later (larger) forces read low: so does n.
  EXPECT_LT(bias, -0.002);
  EXPECT_LT(std::abs(error), 0.2 * std::abs(bias));
  EXPECT_LT(std::abs(*f.taken_out.n - 1.5), 2.0 * *f.taken_out.n_std);
  // ln k and n move together (δ in metres: ln δ < 0); the shifts added keep it so.
  ASSERT_TRUE(f.taken_out.k_n_correlation);
  EXPECT_GT(*f.taken_out.k_n_correlation, 0.5);
}

TEST(StiffnessContact, StepsWithoutTimingGetOnlyTheHysteresisTakenOut) {
  StepMean before;  // not in contact yet: left as it is
  before.width = 0.0701;
  before.force = 0.02;
  StepMean near;  // 50 µm past contact: the branch is 1 − 1/e of the way to loading
  near.width = 0.07 - 50e-6;
  near.force = 1.0;
  StepMean far;
  far.width = 0.069;
  far.force = 4.0;
  StiffnessOptions o;
  const auto out = elastic_step_forces({before, near, far}, 0.07, o);
  ASSERT_EQ(out.size(), 3U);
  EXPECT_DOUBLE_EQ(out[0].force, 0.02);
  EXPECT_NEAR(out[1].force, 1.0 / (1.0 + 0.005 * (1.0 - std::exp(-1.0))), 1e-12);
  EXPECT_NEAR(out[2].force, 4.0 / 1.005, 1e-9);
}

TEST(StiffnessContact, CreepIsAddedBackFromTheStepTimes) {
  // One step held from t = 0, averaged over [1, 2] s: the relaxed part c·f·(1 − mean e^(−t/τ)).
  StepMean s;
  s.width = 0.069;
  s.force = 4.0;
  s.step_begin = 0.0;
  s.window_begin = 1.0;
  s.window_end = 2.0;
  StiffnessOptions o;
  o.contact_hysteresis = 0.0;
  const auto out = elastic_step_forces({s}, 0.07, o);
  const double mean_decay = 3.0 * (std::exp(-1.0 / 3.0) - std::exp(-2.0 / 3.0));
  EXPECT_NEAR(out[0].force, 4.0 + 0.005 * 4.0 * (1.0 - mean_decay), 1e-12);
}

}  // namespace
}  // namespace palpa::estimation
