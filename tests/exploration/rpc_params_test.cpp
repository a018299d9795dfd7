// The exploration methods' parameters (daemon/exploration/rpc_params.hpp): what each accepts and
// the errors (-32602) it answers otherwise; `recognize` takes "id" like `run` and `export`, and
// "run" as an alias.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "daemon/exploration/rpc_params.hpp"

namespace {

using nlohmann::json;
using namespace palpa::daemon;

constexpr int kInvalidParams = -32602;

TEST(RecognizeParams, TakesIdOrItsAliasRun) {
  for (const char* good : {R"({"id":3})", R"({"run":3})", R"({"id":3,"run":3})"}) {
    auto id = parse_recognize_params(json::parse(good));
    ASSERT_TRUE(id) << good;
    EXPECT_EQ(*id, 3) << good;
  }
}

TEST(RecognizeParams, RefusesTwoDifferentRuns) {
  auto id = parse_recognize_params(json::parse(R"({"id":3,"run":4})"));
  ASSERT_FALSE(id);
  EXPECT_EQ(id.error().code, kInvalidParams);
  EXPECT_EQ(id.error().message, R"(recognize: "id" and "run" name different runs (3, 4))");
}

TEST(RecognizeParams, RefusesAnythingElse) {
  for (const char* bad : {R"({"run":"1"})", R"({"id":"1"})", R"([1])", R"({"run":1,"x":2})",
                          R"({"id":1,"x":2})", R"({})", R"(null)", R"(1)", R"({"id":1.5})"}) {
    auto id = parse_recognize_params(json::parse(bad));
    ASSERT_FALSE(id) << bad;
    EXPECT_EQ(id.error().code, kInvalidParams) << bad;
    EXPECT_EQ(id.error().message,
              R"(recognize: params must be {"id": integer} (or {"run": integer}))")
        << bad;
  }
}

TEST(RunIdParams, TakesIdForRunAndExport) {
  auto id = parse_run_id_params("run", json::parse(R"({"id":12})"));
  ASSERT_TRUE(id);
  EXPECT_EQ(*id, 12);
  // Other members are ignored, as they always were.
  id = parse_run_id_params("export", json::parse(R"({"id":5,"format":"csv"})"));
  ASSERT_TRUE(id);
  EXPECT_EQ(*id, 5);
  for (const char* bad : {R"({"run":1})", R"({"id":"1"})", R"([1])", R"(null)"}) {
    auto e = parse_run_id_params("export", json::parse(bad));
    ASSERT_FALSE(e) << bad;
    EXPECT_EQ(e.error().code, kInvalidParams);
    EXPECT_EQ(e.error().message, R"(export: params must be {"id": integer})");
  }
}

TEST(ExploreParams, TakesLabelPhasesAndWait) {
  auto r = parse_explore_params(json::parse(R"({"label":"cup","phases":["contact","slide"]})"));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->request.label, "cup");
  ASSERT_EQ(r->request.phases.size(), 2u);
  EXPECT_EQ(r->request.phases[0], palpa::estimation::Phase::kContact);
  EXPECT_EQ(r->request.phases[1], palpa::estimation::Phase::kSlide);
  EXPECT_TRUE(r->wait);  // a cell still coming up is waited for unless the caller says not to
  r = parse_explore_params(json());
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->request.label);
  EXPECT_TRUE(r->request.phases.empty());
  EXPECT_TRUE(r->wait);
  r = parse_explore_params(json::parse(R"({"wait":false})"));
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->wait);
}

TEST(ExploreParams, RefusesWhatItDoesNotKnow) {
  const std::pair<const char*, const char*> cases[] = {
      {R"([1])", "explore: params must be an object"},
      {R"({"label":""})", "explore: label must be a non-empty string"},
      {R"({"label":3})", "explore: label must be a non-empty string"},
      {R"({"phases":"contact"})", "explore: phases must be an array of phase names"},
      {R"({"phases":["lift"]})",
       R"(explore: phases: unknown phase "lift" (pad_calibration, contact, rotate, squeeze, slide))"},
      {R"({"speed":1})", R"(explore: unknown parameter "speed")"},
      {R"({"wait":1})", "explore: wait must be true or false"},
      {R"({"wait":"no"})", "explore: wait must be true or false"},
  };
  for (const auto& [params, message] : cases) {
    auto r = parse_explore_params(json::parse(params));
    ASSERT_FALSE(r) << params;
    EXPECT_EQ(r.error().code, kInvalidParams) << params;
    EXPECT_EQ(r.error().message, message) << params;
  }
}

TEST(AckFaultParams, ReleaseOrNothing) {
  EXPECT_EQ(parse_ack_fault_params(json()).value(), false);
  EXPECT_EQ(parse_ack_fault_params(json::parse(R"({"release":true})")).value(), true);
  EXPECT_EQ(parse_ack_fault_params(json::parse(R"({"release":false})")).value(), false);
  auto r = parse_ack_fault_params(json::parse(R"({"release":1})"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "ack_fault: release must be true or false");
  r = parse_ack_fault_params(json::parse(R"({"force":1})"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, kInvalidParams);
  EXPECT_EQ(r.error().message, R"(ack_fault: params must be {"release": bool} or absent)");
}

TEST(AbortParams, ReasonOrTheDefault) {
  EXPECT_EQ(parse_abort_params(json()).value(), "requested over the socket");
  EXPECT_EQ(parse_abort_params(json::parse(R"({"reason":"lunch"})")).value(), "lunch");
  auto r = parse_abort_params(json::parse(R"({"reason":3})"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "abort: reason must be a string");
  r = parse_abort_params(json::parse(R"([1])"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, kInvalidParams);
  EXPECT_EQ(r.error().message, R"(abort: params must be {"reason": string} or absent)");
}

}  // namespace
