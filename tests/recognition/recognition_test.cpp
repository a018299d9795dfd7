// Recognition on synthetic features with known truth: labels, probabilities, the open-set gate,
// determinism, and rejection of bad features.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "estimation/recognition/chi_squared.hpp"
#include "estimation/recognition/evaluation.hpp"
#include "estimation/recognition/from_estimate.hpp"
#include "estimation/recognition/recognizer.hpp"
#include "tests/recognition/synthetic.hpp"

namespace palpa::recognition {
namespace {

using testing::draw;
using testing::synthetic_objects;
using testing::training_set;

RecognitionConfig small_config() {
  RecognitionConfig c;
  c.forest.n_trees = 40;
  c.samples_per_estimate = 30;
  return c;
}

TEST(RecognitionChiSquared, MatchesTabulatedQuantiles) {
  EXPECT_NEAR(chi_squared_quantile(0.95, 1), 3.841459, 1e-5);
  EXPECT_NEAR(chi_squared_quantile(0.999, 3), 16.26624, 1e-4);
  EXPECT_NEAR(chi_squared_quantile(0.999, 4), 18.46683, 1e-4);
  EXPECT_NEAR(chi_squared_quantile(0.5, 10), 9.341818, 1e-5);
  // χ²(2) is exponential: P(X ≤ x) = 1 − e^{−x/2}.
  EXPECT_NEAR(chi_squared_cdf(3.0, 2), 1.0 - std::exp(-1.5), 1e-12);
  EXPECT_NEAR(chi_squared_cdf(40.0, 2), 1.0 - std::exp(-20.0), 1e-12);
}

TEST(RecognitionFeatures, ScalesAndRejectsBadValues) {
  Features f;
  f.mass = Measured{0.2, 0.002};
  f.stiffness = Measured{3000.0, 30.0};
  f.mu_s = Measured{0.7, 0.01};
  f.mu_k = Measured{0.5, 0.02};
  auto s = scale(f);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_DOUBLE_EQ(s->value[kLogMass], std::log(0.2));
  EXPECT_DOUBLE_EQ(s->std[kLogMass], 0.01);
  EXPECT_DOUBLE_EQ(s->value[kLogStiffness], std::log(3000.0));
  EXPECT_DOUBLE_EQ(s->std[kLogStiffness], 0.01);
  EXPECT_EQ(s->value[kRigid], 0.0);
  EXPECT_EQ(s->value[kMuK], 0.5);

  auto nan_mass = f;
  nan_mass.mass->value = std::numeric_limits<double>::quiet_NaN();
  auto r = scale(nan_mass);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("mass"), std::string::npos) << r.error().message;

  auto nan_std = f;
  nan_std.mu_k->std = std::numeric_limits<double>::quiet_NaN();
  r = scale(nan_std);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("mu_k"), std::string::npos) << r.error().message;

  auto no_mu = f;
  no_mu.mu_s.reset();
  r = scale(no_mu);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("mu_s: missing"), std::string::npos) << r.error().message;

  auto rigid_with_k = f;
  rigid_with_k.rigid = true;
  EXPECT_FALSE(scale(rigid_with_k));

  auto rigid = f;
  rigid.rigid = true;
  rigid.stiffness.reset();
  s = scale(rigid);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->value[kRigid], 1.0);
  EXPECT_EQ(s->value[kLogStiffness], kRigidLogStiffness);
}

TEST(RecognitionFeatures, EffectiveStiffnessOfAPowerLaw) {
  const auto lin = effective_stiffness(3000.0, 1.0, 30.0);
  EXPECT_DOUBLE_EQ(lin.value, 3000.0);
  EXPECT_DOUBLE_EQ(lin.std, 30.0);
  // f = k d²: at 5 N, d = sqrt(5/k), F/d = sqrt(5 k).
  const auto quad = effective_stiffness(2e6, 2.0, 2e4);
  EXPECT_NEAR(quad.value, std::sqrt(5.0 * 2e6), 1e-6);
  EXPECT_NEAR(quad.std / quad.value, 0.005, 1e-12);
}

TEST(RecognitionForest, WellSeparatedObjectsGetTheirLabels) {
  const auto train = training_set(4, 11);
  auto model = Recognizer::train(train, small_config());
  ASSERT_TRUE(model) << model.error().message;
  ASSERT_EQ(model->classes().size(), 4u);
  std::mt19937_64 rng(99);
  for (const auto& t : synthetic_objects()) {
    for (int i = 0; i < 5; ++i) {
      auto r = model->recognize(draw(t, rng));
      ASSERT_TRUE(r) << r.error().message;
      EXPECT_FALSE(r->unknown) << t.label << " d2=" << r->distance2 << " bound=" << r->bound2;
      ASSERT_TRUE(r->label);
      EXPECT_EQ(*r->label, t.label);
      EXPECT_GT(r->probability, 0.8);
      EXPECT_EQ(r->nearest, t.label);
      double sum = 0.0;
      for (const auto& c : r->candidates) {
        sum += c.probability;
      }
      EXPECT_NEAR(sum, 1.0, 1e-12);
      for (std::size_t k = 1; k < r->candidates.size(); ++k) {
        EXPECT_GE(r->candidates[k - 1].probability, r->candidates[k].probability);
      }
      auto p = model->probabilities(draw(t, rng));
      ASSERT_TRUE(p);
      EXPECT_NEAR(std::accumulate(p->begin(), p->end(), 0.0), 1.0, 1e-12);
    }
  }
}

TEST(RecognitionOpenSet, FarExplorationIsUnknownWhateverTheForestSays) {
  auto model = Recognizer::train(training_set(4, 12), small_config());
  ASSERT_TRUE(model) << model.error().message;
  // Between bravo and charlie in every feature: the forest must vote for someone, but it is many
  // spreads away from both.
  Features f;
  f.mass = Measured{0.275, 0.0008};
  f.stiffness = Measured{3500.0, 35.0};
  f.mu_s = Measured{0.575, 0.01};
  f.mu_k = Measured{0.45, 0.01};
  auto r = model->recognize(f);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->unknown);
  EXPECT_FALSE(r->label);
  EXPECT_FALSE(r->candidates.empty());
  EXPECT_GT(r->distance2, r->bound2);

  // A compliant model has nothing to compare a rigid exploration with.
  std::vector<LabelledFeatures> compliant;
  for (const auto& e : training_set(4, 13)) {
    if (!e.features.rigid) {
      compliant.push_back(e);
    }
  }
  auto cm = Recognizer::train(compliant, small_config());
  ASSERT_TRUE(cm);
  std::mt19937_64 rng(5);
  auto rr = cm->recognize(draw(synthetic_objects()[3], rng));
  ASSERT_TRUE(rr);
  EXPECT_TRUE(rr->unknown);

  // With the gate off the same exploration gets the forest's label.
  auto off = small_config();
  off.open_set_quantile = 0.0;
  auto om = Recognizer::train(training_set(4, 12), off);
  ASSERT_TRUE(om);
  auto ro = om->recognize(f);
  ASSERT_TRUE(ro);
  EXPECT_FALSE(ro->unknown);
  EXPECT_TRUE(ro->label);
}

// A spread the estimate did not give is unknown, not zero: the feature drops out of the distance.
// (Read as 0, a μ_s 0.3 off its class put bravo out of every bound.)
TEST(RecognitionOpenSet, AMissingSpreadMakesTheFeatureUnusableNotExact) {
  auto model = Recognizer::train(training_set(4, 14), small_config());
  ASSERT_TRUE(model) << model.error().message;
  std::mt19937_64 rng(8);
  const Features f = draw(synthetic_objects()[1], rng);  // bravo
  estimation::Estimate e;
  e.mass = estimation::MassEstimate{f.mass->value, f.mass->std};
  estimation::StiffnessEstimate st;
  st.model = estimation::StiffnessModel::kLinear;
  st.k = f.stiffness->value;
  st.n = 1.0;
  st.std = f.stiffness->std;
  e.stiffness = st;
  estimation::FrictionEstimate fr;
  fr.mu_s = f.mu_s->value + 0.3;  // far off, and without a spread
  fr.mu_k = f.mu_k->value;
  fr.mu_k_std = f.mu_k->std;
  e.friction = fr;
  const Features g = features_from(e);
  ASSERT_TRUE(g.mu_s);
  EXPECT_EQ(g.mu_s->std, kUnknownSpread);
  auto r = model->recognize(g);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->nearest, "bravo");
  EXPECT_LT(r->distance2, r->bound2);
  EXPECT_NEAR(r->bound2, chi_squared_quantile(0.999, 3), 1e-9);  // three features compared

  // In training: an estimate without a spread still gives its value; the class's estimate spread
  // comes from the trials that have one.
  auto train = training_set(4, 15);
  train[0].features.mu_k->std = kUnknownSpread;
  auto m = Recognizer::train(train, small_config());
  ASSERT_TRUE(m) << m.error().message;
  for (const auto& c : m->classes()) {
    EXPECT_TRUE(c.spread.allFinite()) << c.label;
  }
}

// The label is never a class the exploration is outside the bound of, and an answer is unknown
// exactly when no voted class is in bound. A near cluster (objects four mass spreads apart, equal
// otherwise) gives the forest votes for both neighbours.
TEST(RecognitionOpenSet, LabelAndGateAgreeOnANearCluster) {
  std::vector<testing::Truth> near = {{"echo", 0.150, 1800.0, 0.60, 0.45},
                                      {"foxtrot", 0.1518, 1800.0, 0.60, 0.45},
                                      {"golf", 0.25, 4000.0, 0.70, 0.55}};
  std::mt19937_64 rng(61);
  std::vector<LabelledFeatures> train;
  for (const auto& t : near) {
    for (int i = 0; i < 4; ++i) {
      train.push_back({t.label, draw(t, rng)});
    }
  }
  auto model = Recognizer::train(train, small_config());
  ASSERT_TRUE(model) << model.error().message;
  int right = 0, known = 0, tests = 0, overruled = 0;
  for (int i = 0; i < 200; ++i) {
    const auto& t = near[static_cast<std::size_t>(i % 2)];
    auto r = model->recognize(draw(t, rng));
    ASSERT_TRUE(r) << r.error().message;
    ++tests;
    bool any_in_bound = false;
    for (const auto& c : r->candidates) {
      any_in_bound = any_in_bound || c.in_bound;
      if (r->label && c.label == *r->label) {
        EXPECT_TRUE(c.in_bound) << "label " << c.label << " is outside its bound";
      }
    }
    EXPECT_EQ(r->unknown, !any_in_bound);
    EXPECT_EQ(r->unknown, !r->label);
    if (r->label) {
      ++known;
      right += *r->label == t.label ? 1 : 0;
      overruled += *r->label != r->candidates.front().label ? 1 : 0;
    }
  }
  std::cout << "near cluster: " << known << " of " << tests << " known, " << right << " right, "
            << overruled << " where the top vote was outside its bound\n";
  // Four spreads apart, the two overlap little: most draws are known and right.
  EXPECT_GT(known, tests * 8 / 10);
  EXPECT_GT(right, known * 8 / 10);
}

// An object rigid in some trials and compliant in others trains (a mixed class) and is recognised
// from either kind of exploration; its stiffness is left out of the distance.
TEST(RecognitionOpenSet, AnObjectBothRigidAndCompliantIsAMixedClass) {
  auto train = training_set(4, 16);
  std::mt19937_64 rng(17);
  const testing::Truth hotel_soft{"hotel", 0.5, 9.0e5, 0.5, 0.4};
  const testing::Truth hotel_rigid{"hotel", 0.5, -1.0, 0.5, 0.4};
  for (int i = 0; i < 4; ++i) {
    train.push_back({"hotel", draw(i % 2 == 0 ? hotel_soft : hotel_rigid, rng)});
  }
  auto model = Recognizer::train(train, small_config());
  ASSERT_TRUE(model) << model.error().message;
  bool found = false;
  for (const auto& c : model->classes()) {
    if (c.label == "hotel") {
      found = true;
      EXPECT_FALSE(c.rigid);
      EXPECT_DOUBLE_EQ(c.mean[kRigid], 0.5);
    }
  }
  EXPECT_TRUE(found);
  for (const auto& t : {hotel_soft, hotel_rigid}) {
    for (int i = 0; i < 5; ++i) {
      auto r = model->recognize(draw(t, rng));
      ASSERT_TRUE(r) << r.error().message;
      ASSERT_TRUE(r->label) << "d2 " << r->distance2 << " bound " << r->bound2;
      EXPECT_EQ(*r->label, "hotel");
    }
  }
}

// The power-law secant's spread includes n's, with the k–n correlation: checked against drawing
// (ln k, n) from their joint normal and taking the scatter of the secant.
TEST(RecognitionFeatures, PowerLawSecantSpreadIncludesTheExponent) {
  const double k = 3e6, n = 1.5, k_rel = 0.05, n_std = 0.004;
  for (const double rho : {-0.99, -0.5, 0.0}) {
    SCOPED_TRACE(rho);
    const auto s = effective_stiffness(k, n, k_rel * k, n_std, rho);
    std::mt19937_64 rng(3);
    std::normal_distribution<double> z(0.0, 1.0);
    double sum = 0.0, sq = 0.0;
    const int draws = 20000;
    for (int i = 0; i < draws; ++i) {
      const double z1 = z(rng), z2 = rho * z1 + std::sqrt(1.0 - rho * rho) * z(rng);
      const double v = effective_stiffness(k * std::exp(k_rel * z1), n + n_std * z2, 0.0).value;
      sum += v;
      sq += v * v;
    }
    const double mean = sum / draws;
    const double sd = std::sqrt(sq / draws - mean * mean);
    EXPECT_NEAR(s.std / sd, 1.0, 0.05) << s.std << " vs " << sd;
  }
  // Without n's spread: k's alone, divided by n (the earlier formula).
  EXPECT_NEAR(effective_stiffness(k, n, k_rel * k).std / effective_stiffness(k, n, k_rel * k).value,
              k_rel / n, 1e-12);
  // An unknown correlation takes the widest spread.
  EXPECT_GE(effective_stiffness(k, n, k_rel * k, n_std, std::nullopt).std,
            effective_stiffness(k, n, k_rel * k, n_std, -0.99).std);
}

// Student's t against tabulated two-sided 5 % and 0.1 % points, and its normal equivalent.
TEST(RecognitionChiSquared, StudentTAndItsNormalEquivalent) {
  EXPECT_NEAR(student_t_two_sided_tail(12.706, 1.0), 0.05, 1e-4);
  EXPECT_NEAR(student_t_two_sided_tail(2.776, 4.0), 0.05, 1e-4);
  EXPECT_NEAR(student_t_two_sided_tail(12.924, 3.0), 0.001, 1e-5);
  EXPECT_NEAR(student_t_two_sided_tail(0.0, 3.0), 1.0, 1e-12);
  EXPECT_NEAR(chi_squared_upper_tail(3.8415, 1), 0.05, 1e-5);
  EXPECT_NEAR(chi_squared_upper_tail(200.0, 1), 2.0 * 0.5 * std::erfc(10.0), 1e-30);
  // As far out in t(4) as 1.96 is in the normal.
  EXPECT_NEAR(normal_equivalent_square(2.776, 4.0), 1.96 * 1.96, 2e-3);
  EXPECT_NEAR(normal_equivalent_square(12.924, 3.0), 3.2905 * 3.2905, 1e-2);
  EXPECT_DOUBLE_EQ(normal_equivalent_square(3.0, 1e9), 9.0);
  // A term far out still maps far out (the tail is taken exactly, not as 1 − cdf).
  EXPECT_GT(normal_equivalent_square(1e4, 3.0), 40.0);
}

TEST(RecognitionForest, DeterministicForASeed) {
  const auto train = training_set(3, 21);
  auto a = Recognizer::train(train, small_config());
  auto b = Recognizer::train(train, small_config());
  ASSERT_TRUE(a && b);
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20; ++i) {
    const auto t = synthetic_objects()[static_cast<std::size_t>(i % 4)];
    auto f = draw(t, rng);
    f.mass->value *= 1.0 + 0.02 * (i % 3);  // also points away from the class centres
    EXPECT_EQ(*a->probabilities(f), *b->probabilities(f));
  }
}

TEST(RecognitionForest, RejectsBadTrainingSetsAndFeatures) {
  auto train = training_set(3, 31);
  train[2].features.stiffness->value = std::numeric_limits<double>::quiet_NaN();
  auto m = Recognizer::train(train, small_config());
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("example 2"), std::string::npos) << m.error().message;

  const auto all = training_set(3, 31);
  std::vector<LabelledFeatures> one(all.begin(), all.begin() + 3);  // a single object
  EXPECT_FALSE(Recognizer::train(one, small_config()));

  auto bad = small_config();
  bad.forest.active_var_count = 9;
  EXPECT_FALSE(Recognizer::train(training_set(3, 31), bad));

  auto good = Recognizer::train(training_set(3, 31), small_config());
  ASSERT_TRUE(good);
  Features f = training_set(1, 1)[0].features;
  f.mu_k->value = std::numeric_limits<double>::infinity();
  auto r = good->recognize(f);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("mu_k: not finite"), std::string::npos) << r.error().message;
}

TEST(RecognitionEvaluation, LeaveOneOutOnSeparatedObjects) {
  const auto data = training_set(4, 41);
  auto ev = leave_one_trial_out(data, small_config());
  ASSERT_TRUE(ev) << ev.error().message;
  EXPECT_EQ(ev->tests, 16);
  EXPECT_EQ(ev->mean_gated_accuracy, 1.0);
  EXPECT_EQ(ev->wrongly_unknown, 0);
  auto os = leave_one_object_out(data, small_config());
  ASSERT_TRUE(os) << os.error().message;
  EXPECT_EQ(os->unknown_tests, 4 * 4 * 4);
  EXPECT_EQ(os->mean_unknown_share, 1.0);
  EXPECT_EQ(os->known_wrongly_unknown_share, 0.0);
}

TEST(RecognitionThesis, BaselineTrainsWithItsOwnForest) {
  auto m = Recognizer::train(training_set(4, 51), RecognitionConfig::thesis());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->info().config.forest.n_trees, 15);
  // 16 estimates, each augmented to 10 samples (itself and 9 noisy copies).
  EXPECT_EQ(m->info().training_samples, 16 * 10);
  std::mt19937_64 rng(3);
  auto r = m->recognize(draw(synthetic_objects()[0], rng));
  ASSERT_TRUE(r);
  double sum = 0.0;
  for (const auto& c : r->candidates) {
    sum += c.probability;
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

// The thesis baseline uses only what the thesis measured (physics.md §3.5): mass, stiffness and
// μ_s, no μ_k. Two objects told apart by μ_k alone: palpa separates them, the thesis baseline
// cannot, its answer does not change with μ_k (or without it), and its classes hold no μ_k.
TEST(RecognitionThesis, BaselineUsesNoMuK) {
  const std::vector<testing::Truth> twins = {{"low_k", 0.25, 4000.0, 0.70, 0.40},
                                             {"high_k", 0.25, 4000.0, 0.70, 0.60}};
  std::mt19937_64 rng(77);
  std::vector<LabelledFeatures> train;
  for (const auto& t : twins) {
    for (int i = 0; i < 4; ++i) {
      train.push_back({t.label, draw(t, rng)});
    }
  }
  EXPECT_TRUE(uses_feature(Method::kPalpa, kMuK));
  EXPECT_FALSE(uses_feature(Method::kThesis, kMuK));
  for (int j : {kLogMass, kLogStiffness, kRigid, kMuS}) {
    EXPECT_TRUE(uses_feature(Method::kThesis, j)) << j;
  }
  auto palpa = Recognizer::train(train, small_config());
  auto thesis = Recognizer::train(train, RecognitionConfig::thesis());
  ASSERT_TRUE(palpa && thesis);
  for (const auto& c : thesis->classes()) {
    EXPECT_EQ(c.mean[kMuK], 0.0) << c.label;
    EXPECT_EQ(c.trial_std[kMuK], 0.0) << c.label;
    EXPECT_EQ(c.estimate_std[kMuK], 0.0) << c.label;
    EXPECT_EQ(c.spread[kMuK], 0.0) << c.label;
  }
  int palpa_right = 0;
  double thesis_true = 0.0;  // the thesis forest's mean probability of the true twin
  for (int i = 0; i < 20; ++i) {
    const auto& t = twins[static_cast<std::size_t>(i % 2)];
    Features f = draw(t, rng);
    auto p = palpa->recognize(f);
    ASSERT_TRUE(p);
    palpa_right += p->label == t.label ? 1 : 0;
    auto with = thesis->probabilities(f);
    f.mu_k = Measured{0.9, 0.01};
    auto other = thesis->probabilities(f);
    f.mu_k.reset();
    auto without = thesis->probabilities(f);
    ASSERT_TRUE(with && other && without) << (without ? "" : without.error().message);
    EXPECT_EQ(*with, *other);
    EXPECT_EQ(*with, *without);
    const auto& classes = thesis->classes();
    const auto truth = std::find_if(classes.begin(), classes.end(),
                                    [&](const ClassStats& c) { return c.label == t.label; });
    thesis_true += (*with)[static_cast<std::size_t>(truth - classes.begin())] / 20.0;
    // The open-set distance leaves μ_k out too (three features compared: ln mass, ln k, μ_s).
    auto r = thesis->recognize(f);
    ASSERT_TRUE(r);
    EXPECT_DOUBLE_EQ(r->bound2, chi_squared_quantile(0.999, 3));
  }
  EXPECT_EQ(palpa_right, 20);
  // Twins to the thesis: it cannot tell which, its mean probability of the true one is a coin's.
  std::cout << "thesis baseline on objects apart in mu_k only: mean p(true) " << thesis_true
            << "\n";
  EXPECT_GT(thesis_true, 0.25);
  EXPECT_LT(thesis_true, 0.75);
  // An exploration without μ_k trains the thesis baseline; palpa needs it.
  for (auto& e : train) {
    e.features.mu_k.reset();
  }
  EXPECT_TRUE(Recognizer::train(train, RecognitionConfig::thesis()));
  auto refused = Recognizer::train(train, small_config());
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("mu_k"), std::string::npos) << refused.error().message;
}

}  // namespace
}  // namespace palpa::recognition
