#include "estimation/estimate_json.hpp"

#include <gtest/gtest.h>

namespace palpa::estimation {
namespace {

TEST(EstimationJson, ShapeOfInterfacesAndRoundTrip) {
  Estimate e;
  e.trace = "a.jsonl";
  e.label = "denkmit_m";
  e.mass = MassEstimate{0.2801, 0.0011};
  ComEstimate com;
  com.value = {0.0061, std::nullopt, 0.0016};
  com.std = {0.0002, 0.02, 0.0004};
  com.observable = {true, false, true};
  e.com = com;
  e.pad = PadEstimate{"quadratic", 5.31e6, 2.0, 4e4, std::nullopt};
  StiffnessEstimate st;
  st.model = StiffnessModel::kLinear;
  st.k = 3418.0;
  st.n = 1.0;
  st.std = 21.0;
  e.stiffness = st;
  FrictionEstimate f;
  f.mu_s = 0.81;
  f.mu_k = 0.63;
  f.sigma = 0.5;
  f.mu_s_std = 0.01;
  f.mu_k_std = 0.01;
  f.sigma_std = 0.1;
  e.friction = f;
  e.warnings = {"com y: not observable"};
  const auto j = to_json(e);
  EXPECT_EQ(j["mass"]["value"], 0.2801);
  EXPECT_TRUE(j["com"]["value"][1].is_null());
  EXPECT_EQ(j["com"]["observable"][1], false);
  EXPECT_EQ(j["stiffness"]["model"], "linear");
  EXPECT_EQ(j["friction"]["std"].size(), 3u);
  EXPECT_EQ(j["pad"]["k"], 5.31e6);
  auto back = estimate_from_json(j);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(to_json(*back), j);
}

TEST(EstimationJson, RigidIsAllNullAndMissingQuantitiesAreNull) {
  Estimate e;
  e.trace = "r";
  e.stiffness = StiffnessEstimate{};
  const auto j = to_json(e);
  EXPECT_EQ(j["stiffness"]["model"], "rigid");
  EXPECT_TRUE(j["stiffness"]["k"].is_null());
  EXPECT_TRUE(j["stiffness"]["n"].is_null());
  EXPECT_TRUE(j["stiffness"]["std"].is_null());
  EXPECT_TRUE(j["mass"].is_null());
  EXPECT_TRUE(j["friction"].is_null());
}

// A power law carries the k–n correlation (only there: the other stiffness shapes are unchanged).
TEST(EstimationJson, PowerLawCarriesTheKnCorrelation) {
  Estimate e;
  e.trace = "p";
  StiffnessEstimate s;
  s.model = StiffnessModel::kPower;
  s.k = 3e6;
  s.n = 1.5;
  s.std = 1e5;
  s.n_std = 0.004;
  s.k_n_correlation = -0.98;
  e.stiffness = s;
  const auto j = to_json(e);
  EXPECT_EQ(j["stiffness"]["k_n_correlation"], -0.98);
  auto back = estimate_from_json(j);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->stiffness->k_n_correlation, -0.98);
  auto bad = j;
  bad["stiffness"]["k_n_correlation"] = 1.5;
  EXPECT_FALSE(estimate_from_json(bad));
  e.stiffness->model = StiffnessModel::kLinear;
  e.stiffness->k_n_correlation.reset();
  EXPECT_FALSE(to_json(e)["stiffness"].contains("k_n_correlation"));
}

TEST(EstimationJson, StrictOnTypes) {
  auto j = nlohmann::json::parse(R"({"trace":"x","mass":{"value":"heavy","std":1}})");
  auto e = estimate_from_json(j);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("mass.value"), std::string::npos);
  EXPECT_FALSE(estimate_from_json(nlohmann::json::parse(R"({"mass":null})")));
  EXPECT_TRUE(estimate_from_json(nlohmann::json::parse(R"({"trace":"x","run_id":7})")));
}

}  // namespace
}  // namespace palpa::estimation
