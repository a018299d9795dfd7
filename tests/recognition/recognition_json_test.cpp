// The recognition JSON (interfaces.md, "Result of recognize") and recognition from a whole
// estimate, as palpad makes it after each run.
#include <gtest/gtest.h>

#include <limits>

#include "estimation/recognition/recognition_json.hpp"
#include "tests/recognition/synthetic.hpp"

namespace palpa::recognition {
namespace {

using nlohmann::json;

TEST(RecognitionJson, KnownAndUnknownInTheInterfaceShape) {
  Recognition r;
  r.label = "alpha";
  r.probability = 0.75;
  r.candidates = {{"alpha", 0.75, true}, {"bravo", 0.25, false}};
  r.nearest = "alpha";
  r.distance2 = 2.5;
  r.bound2 = 18.5;
  EXPECT_EQ(
      to_json(r, "run 3"),
      json::parse(R"({"trace": "run 3", "label": "alpha", "probability": 0.75, "unknown": false,
              "candidates": [{"label": "alpha", "probability": 0.75, "in_bound": true},
                             {"label": "bravo", "probability": 0.25, "in_bound": false}],
              "open_set": {"nearest": "alpha", "distance2": 2.5, "bound2": 18.5}})"));

  r.unknown = true;
  r.label.reset();
  r.nearest.clear();
  r.distance2 = std::numeric_limits<double>::infinity();
  const json u = to_json(r, "x.jsonl");
  EXPECT_EQ(u["label"], nullptr);
  EXPECT_EQ(u["probability"], nullptr);
  EXPECT_EQ(u["unknown"], true);
  EXPECT_EQ(u["candidates"].size(), 2U);  // the forest's votes are still reported
  EXPECT_EQ(u["open_set"]["nearest"], nullptr);
  EXPECT_EQ(u["open_set"]["distance2"], nullptr);
}

estimation::Estimate estimate_of(const Features& f) {
  estimation::Estimate e;
  e.mass = estimation::MassEstimate{f.mass->value, f.mass->std};
  estimation::StiffnessEstimate s;
  if (f.rigid) {
    s.model = estimation::StiffnessModel::kRigid;
  } else {
    s.model = estimation::StiffnessModel::kLinear;
    s.k = f.stiffness->value;
    s.n = 1.0;
    s.std = f.stiffness->std;
  }
  e.stiffness = s;
  estimation::FrictionEstimate fr;
  fr.mu_s = f.mu_s->value;
  fr.mu_s_std = f.mu_s->std;
  fr.mu_k = f.mu_k->value;
  fr.mu_k_std = f.mu_k->std;
  e.friction = fr;
  return e;
}

TEST(RecognitionJson, AnEstimateIsRecognisedOrSaysWhatItLacks) {
  RecognitionConfig c;
  c.forest.n_trees = 30;
  c.samples_per_estimate = 20;
  auto model = Recognizer::train(testing::training_set(4, 5), c);
  ASSERT_TRUE(model) << model.error().message;
  std::mt19937_64 rng(99);
  for (const auto& t : testing::synthetic_objects()) {
    auto r = recognize_estimate(*model, estimate_of(testing::draw(t, rng)));
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_TRUE(r->label) << t.label;
    EXPECT_EQ(*r->label, t.label);
  }
  auto e = estimate_of(testing::draw(testing::synthetic_objects()[0], rng));
  e.friction.reset();
  e.warnings.push_back("slide: phase not in the trace");
  auto r = recognize_estimate(*model, e);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("mu_s: missing"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("slide: phase not in the trace"), std::string::npos)
      << r.error().message;

  auto nan = estimate_of(testing::draw(testing::synthetic_objects()[1], rng));
  nan.mass->value = std::numeric_limits<double>::quiet_NaN();
  r = recognize_estimate(*model, nan);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("mass"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace palpa::recognition
