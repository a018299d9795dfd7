#include "estimation/trace.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <vector>

namespace palpa::estimation {
namespace {

const char* k_header =
    R"({"format":"palpa-trace","version":1,"label":"x","d_offset":-0.008,"tool":{"R_f_g":[1,0,0,0,1,0,0,0,1]},"pad":{"model":"quadratic","k":5.3e6,"n":2.0},"future":{"a":1}})";
const char* k_sample =
    R"({"t":0.5,"phase":"rotate","step":2,"R":[1,0,0,0,1,0,0,0,1],"width":0.05,"grip":5.0,"f1":[0.1,0.2,-5,0.001,0.002,0.003],"f2":[0,0,-5,0,0,0],"unknown":7})";

Result<Trace> parse(const std::string& text) {
  std::istringstream in(text);
  return read_trace(in);
}

TEST(EstimationTrace, ReadsHeaderSamplesAndEventsIgnoringUnknownFields) {
  const std::string text = std::string(k_header) + "\n" +
                           R"({"t":0.4,"event":"settled","phase":"rotate","step":2})" + "\n" +
                           k_sample + "\n";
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
      {R"({"t":1,"phase":"rotate","step":0,"width":0.05,"f1":[0,0,0,0,0],"f2":[0,0,0,0,0,0]})",
       "line 2: field f1"},
      {R"({"t":1,"phase":"rotate","step":0,"width":0.05,"f2":[0,0,0,0,0,0]})",
       "line 2: field f1: missing"},
      {R"({"t":1,"phase":"rotate","step":0,"width":1e999,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})",
       "line 2"},
      {R"({"t":1,"phase":"spin","step":0,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})",
       "line 2: field phase"},
      {R"({"t":1,"phase":"slide","step":0,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})",
       "line 2: field v: missing"},
      {R"({"t":1,"phase":"rotate","step":0,"width":0.05,"f1":[0,0,"a",0,0,0],"f2":[0,0,0,0,0,0]})",
       "line 2: field f1[2]: not a number"},
      {R"({"t":1,"phase":"rotate","step":0.5,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})",
       "line 2: field step"},
      {R"({"t":1,"phase":"rotate","step":0,"R":[2,0,0,0,1,0,0,0,1],"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})",
       "line 2: field R: not a rotation"},
      {R"({"t":1,"phase":"rotate","step":0,"width":0.05,"f1":[0,0,NaN,0,0,0],"f2":[0,0,0,0,0,0]})",
       "line 2: not valid JSON"},
      {R"({"t":1,"event":"explode"})", "line 2: field event"},
      {R"({"phase":"rotate","step":0,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})",
       "line 2: field t: missing"},
  };
  for (const auto& c : cases) {
    auto trace = parse(std::string(k_header) + "\n" + c.line + "\n");
    ASSERT_FALSE(trace) << c.line;
    EXPECT_NE(trace.error().message.find(c.expected), std::string::npos)
        << c.line << " -> " << trace.error().message;
  }
}

TEST(EstimationTrace, RejectsBadHeadersAndDecreasingTime) {
  EXPECT_NE(parse(R"({"format":"other","version":1,"d_offset":0})")
                .error()
                .message.find("line 1: field format"),
            std::string::npos);
  EXPECT_NE(parse(R"({"format":"palpa-trace","version":2,"d_offset":0})")
                .error()
                .message.find("field version"),
            std::string::npos);
  EXPECT_NE(parse(R"({"format":"palpa-trace","version":1})")
                .error()
                .message.find("field d_offset: missing"),
            std::string::npos);
  EXPECT_FALSE(parse(""));
  const std::string s1 =
      R"({"t":2,"phase":"contact","step":0,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})";
  const std::string s2 =
      R"({"t":1,"phase":"contact","step":0,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0]})";
  auto t = parse(std::string(k_header) + "\n" + s1 + "\n" + s2 + "\n");
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message.find("line 3: field t: decreases"), std::string::npos);
}

TEST(EstimationTrace, ALineLongerThanTheBoundIsAnErrorNamingItsNumber) {
  // Exactly at the bound the line is read (and fails as JSON, being padding); one byte more is
  // refused before it is parsed, naming the line and the bound.
  const std::string at_bound(kMaxTraceLineBytes, ' ');
  const std::string over = std::string(kMaxTraceLineBytes + 1, 'x');
  auto ok = parse(std::string(k_header) + "\n" + at_bound + "\n" + k_sample + "\n");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->samples.size(), 1u);
  auto r = parse(std::string(k_header) + "\n" + k_sample + "\n" + over + "\n");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "line 3: longer than " + std::to_string(kMaxTraceLineBytes) +
                                   " bytes (the bound of one trace line)");
  // Without a final newline too.
  auto last = parse(std::string(k_header) + "\n" + over);
  ASSERT_FALSE(last);
  EXPECT_NE(last.error().message.find("line 2: longer than"), std::string::npos);
}

TEST(EstimationTrace, WriteThenReadGivesTheSameTrace) {
  auto trace = parse(std::string(k_header) + "\n" +
                     R"({"t":0.4,"event":"settled","phase":"rotate","step":2})" + "\n" + k_sample +
                     "\n" + R"({"t":0.6,"event":"abort","reason":"fault"})" + "\n");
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

// Every number the writer prints reads back to the same double, bit for bit: the awkward ones (0.1,
// the smallest normal and subnormal, the largest finite, -0.0, 1e-300) and random bit patterns over
// the whole finite range, in every numeric field of a sample; and steps up to the largest int.
TEST(EstimationTrace, WrittenNumbersReadBackBitExact) {
  constexpr double kMax = std::numeric_limits<double>::max();
  std::vector<double> values = {0.1,
                                0.2,
                                1.0 / 3.0,
                                1e-300,
                                -1e-300,
                                -0.0,
                                0.0,
                                5e-324,
                                -5e-324,
                                std::numeric_limits<double>::min(),
                                kMax,
                                -kMax,
                                1e21,
                                1e22,
                                123456789012345678.0,
                                0.07500159633087962,
                                2.8883864528816175e-05,
                                9007199254740993.0};
  std::mt19937_64 rng(7);
  while (values.size() < std::size_t{30} * 24) {
    const double d = std::bit_cast<double>(rng());
    if (std::isfinite(d)) {
      values.push_back(d);
    }
  }
  Trace trace;
  trace.header.d_offset = -0.0;
  trace.header.pad = PadEstimate{};
  trace.header.pad->model = "power";
  trace.header.pad->k = 5.3e6;
  trace.header.pad->n = 1.0 / 3.0;
  std::size_t next = 0;
  auto take = [&] { return values[next++ % values.size()]; };
  const std::vector<int> steps = {0, 1, 1000000, std::numeric_limits<int>::max()};
  for (std::size_t i = 0; next < values.size(); ++i) {
    Sample s;
    s.t =
        static_cast<double>(i) * 0.01;  // non-decreasing; the awkward values go in the other fields
    s.phase = Phase::kSlide;
    s.step = steps[i % steps.size()];
    s.width = std::abs(take());
    s.grip = take();
    for (int k = 0; k < 6; ++k) {
      s.f1(k) = take();
    }
    for (int k = 0; k < 6; ++k) {
      s.f2(k) = take();
    }
    s.q = Eigen::Matrix<double, 7, 1>();
    for (int k = 0; k < 7; ++k) {
      (*s.q)(k) = take();
    }
    s.v = Eigen::Vector3d(take(), take(), take());
    trace.samples.push_back(s);
  }
  std::ostringstream out;
  ASSERT_TRUE(write_trace(out, trace));
  auto again = parse(out.str());
  ASSERT_TRUE(again) << again.error().message;
  ASSERT_EQ(again->samples.size(), trace.samples.size());
  auto bits = [](double d) { return std::bit_cast<std::uint64_t>(d); };
  EXPECT_EQ(bits(again->header.d_offset), bits(-0.0));
  EXPECT_EQ(bits(again->header.pad->n), bits(1.0 / 3.0));
  for (std::size_t i = 0; i < trace.samples.size(); ++i) {
    const Sample& a = trace.samples[i];
    const Sample& b = again->samples[i];
    EXPECT_EQ(b.step, a.step);
    std::vector<std::pair<double, double>> pairs = {
        {a.t, b.t}, {a.width, b.width}, {*a.grip, *b.grip}};
    for (int k = 0; k < 6; ++k) {
      pairs.emplace_back(a.f1(k), b.f1(k));
    }
    for (int k = 0; k < 6; ++k) {
      pairs.emplace_back(a.f2(k), b.f2(k));
    }
    for (int k = 0; k < 7; ++k) {
      pairs.emplace_back((*a.q)(k), (*b.q)(k));
    }
    for (int k = 0; k < 3; ++k) {
      pairs.emplace_back((*a.v)(k), (*b.v)(k));
    }
    for (const auto& [written, read] : pairs) {
      ASSERT_EQ(bits(read), bits(written))
          << "sample " << i << ": wrote " << written << ", read " << read;
    }
  }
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
