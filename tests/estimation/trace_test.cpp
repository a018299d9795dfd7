#include "estimation/trace.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace palpa::estimation {
namespace {

const char* kHeader =
    R"({"format":"palpa-trace","version":1,"label":"x","d_offset":-0.008,"tool":{"R_f_g":[1,0,0,0,1,0,0,0,1]},"pad":{"model":"quadratic","k":5.3e6,"n":2.0},"future":{"a":1}})";
const char* kSample =
    R"({"t":0.5,"phase":"rotate","step":2,"R":[1,0,0,0,1,0,0,0,1],"width":0.05,"grip":5.0,"f1":[0.1,0.2,-5,0.001,0.002,0.003],"f2":[0,0,-5,0,0,0],"unknown":7})";

Result<Trace> parse(const std::string& text) {
  std::istringstream in(text);
  return read_trace(in);
}

TEST(EstimationTrace, ReadsHeaderSamplesAndEventsIgnoringUnknownFields) {
  const std::string text = std::string(kHeader) + "\n" +
                           R"({"t":0.4,"event":"settled","phase":"rotate","step":2})" + "\n" +
                           kSample + "\n";
  auto trace = parse(text);
  ASSERT_TRUE(trace) << trace.error().message;
  EXPECT_EQ(trace->header.label, "x");
  EXPECT_DOUBLE_EQ(trace->header.d_offset, -0.008);
  ASSERT_TRUE(trace->header.pad);
  EXPECT_DOUBLE_EQ(trace->header.pad->k, 5.3e6);
  ASSERT_EQ(trace->samples.size(), 1u);
  ASSERT_EQ(trace->events.size(), 1u);
  EXPECT_EQ(trace->events[0].kind, EventKind::kSettled);
  EXPECT_EQ(trace->events[0].sample_index, 0u);
  const Sample& s = trace->samples[0];
  EXPECT_EQ(s.phase, Phase::kRotate);
  EXPECT_EQ(s.step, 2);
  EXPECT_DOUBLE_EQ(s.f1(5), 0.003);
  EXPECT_DOUBLE_EQ(*s.grip, 5.0);
}

TEST(EstimationTrace, ErrorsNameTheLineAndField) {
  struct Case {
    std::string line;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {R"({"t":1,"phase":"rotate","step":0,"width":0.05,"f1":[0,0,0,0,0],"f2":[0,0,0,0,0,0]})", "line 2: field f1"},
      {R"({"t":1,"phase":"rotate","step":0,"width":0.05,"f2":[0,0,0,0,0,0]})", "line 2: field f1: missing"},
      {R"({"t":1,"phase":"rotate","step":0,"width":1e999,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})", "line 2"},
      {R"({"t":1,"phase":"spin","step":0,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})", "line 2: field phase"},
      {R"({"t":1,"phase":"slide","step":0,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})", "line 2: field v: missing"},
      {R"({"t":1,"phase":"rotate","step":0,"width":0.05,"f1":[0,0,"a",0,0,0],"f2":[0,0,0,0,0,0]})", "line 2: field f1[2]: not a number"},
      {R"({"t":1,"phase":"rotate","step":0.5,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})", "line 2: field step"},
      {R"({"t":1,"phase":"rotate","step":0,"R":[2,0,0,0,1,0,0,0,1],"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})", "line 2: field R: not a rotation"},
      {R"({"t":1,"phase":"rotate","step":0,"width":0.05,"f1":[0,0,NaN,0,0,0],"f2":[0,0,0,0,0,0]})", "line 2: not valid JSON"},
      {R"({"t":1,"event":"explode"})", "line 2: field event"},
      {R"({"phase":"rotate","step":0,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})", "line 2: field t: missing"},
  };
  for (const auto& c : cases) {
    auto trace = parse(std::string(kHeader) + "\n" + c.line + "\n");
    ASSERT_FALSE(trace) << c.line;
    EXPECT_NE(trace.error().message.find(c.expected), std::string::npos)
        << c.line << " -> " << trace.error().message;
  }
}

TEST(EstimationTrace, RejectsBadHeadersAndDecreasingTime) {
  EXPECT_NE(parse(R"({"format":"other","version":1,"d_offset":0})").error().message.find("line 1: field format"),
            std::string::npos);
  EXPECT_NE(parse(R"({"format":"palpa-trace","version":2,"d_offset":0})").error().message.find("field version"),
            std::string::npos);
  EXPECT_NE(parse(R"({"format":"palpa-trace","version":1})").error().message.find("field d_offset: missing"),
            std::string::npos);
  EXPECT_FALSE(parse(""));
  const std::string s1 = R"({"t":2,"phase":"contact","step":0,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})";
  const std::string s2 = R"({"t":1,"phase":"contact","step":0,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})";
  auto t = parse(std::string(kHeader) + "\n" + s1 + "\n" + s2 + "\n");
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message.find("line 3: field t: decreases"), std::string::npos);
}

TEST(EstimationTrace, WriteThenReadGivesTheSameTrace) {
  auto trace = parse(std::string(kHeader) + "\n" + R"({"t":0.4,"event":"settled","phase":"rotate","step":2})" +
                     "\n" + kSample + "\n" + R"({"t":0.6,"event":"abort","reason":"fault"})" + "\n");
  ASSERT_TRUE(trace);
  std::ostringstream out;
  ASSERT_TRUE(write_trace(out, *trace));
  auto again = parse(out.str());
  ASSERT_TRUE(again) << again.error().message << "\n" << out.str();
  ASSERT_EQ(again->samples.size(), 1u);
  ASSERT_EQ(again->events.size(), 2u);
  EXPECT_EQ(again->events[1].reason, "fault");
  EXPECT_EQ(again->events[1].sample_index, 1u);
  EXPECT_EQ(again->samples[0].f1, trace->samples[0].f1);
  EXPECT_EQ(*again->samples[0].rotation, *trace->samples[0].rotation);
  EXPECT_EQ(again->header.label, trace->header.label);
}

TEST(EstimationTrace, ReadsEveryShippedTrace) {
  std::ifstream in(std::string(PALPA_TEST_DATA_DIR) + "/traces/denkmit_m.palpa.s102.jsonl");
  ASSERT_TRUE(in);
  auto trace = read_trace(in);
  ASSERT_TRUE(trace) << trace.error().message;
  EXPECT_GT(trace->samples.size(), 3000u);
  EXPECT_EQ(trace->header.label, "denkmit_m");
}

}  // namespace
}  // namespace palpa::estimation
