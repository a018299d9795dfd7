// The run report's page on a shared trace (tests/data/traces) and on hostile input: every section
// present, self-contained, every string from the trace or palpad escaped, "no data" where there is
// nothing to plot.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "estimation/estimate_trace.hpp"
#include "estimation/trace.hpp"
#include "tools/palpactl/run_report.hpp"
#include "tools/palpactl/spread_precision.hpp"

namespace palpactl {
namespace {

namespace fs = std::filesystem;
namespace est = palpa::estimation;
using nlohmann::json;

const fs::path kTrace = fs::path(PALPA_TEST_DATA_DIR) / "traces" / "denkmit_m.palpa.s102.jsonl";

const est::Trace& shared_trace() {
  static const est::Trace trace = [] {
    std::ifstream in(kTrace);
    auto t = est::read_trace(in);
    EXPECT_TRUE(t) << kTrace << ": " << (t ? "" : t.error().message);
    return t ? *t : est::Trace{};
  }();
  return trace;
}

json shared_truth() {
  fs::path p = kTrace;
  p.replace_extension(".truth.json");
  std::ifstream in(p);
  return json::parse(in);
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

void expect_every_section(const std::string& page) {
  for (const char* id : kReportSections) {
    EXPECT_EQ(count(page, std::string("<section id=\"") + id + "\""), 1U) << id;
  }
  EXPECT_EQ(count(page, "<section"), kReportSections.size());
  EXPECT_EQ(count(page, "</section>"), kReportSections.size());
}

// Nothing that runs or is fetched: no script, no link, no image source, no CSS url(); the only
// "http" is the SVG namespace, a name that is never loaded.
void expect_self_contained(const std::string& page) {
  EXPECT_EQ(page.find("<script"), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_EQ(page.find("<img"), std::string::npos);
  EXPECT_EQ(page.find("src="), std::string::npos);
  EXPECT_EQ(page.find("href"), std::string::npos);
  EXPECT_EQ(page.find("url("), std::string::npos);
  EXPECT_EQ(count(page, "http"), count(page, "xmlns=\"http://www.w3.org/2000/svg\""));
}

TEST(RunReport, SharedTraceHasEverySectionAndEveryPlot) {
  ReportInput in;
  in.name = kTrace.string();
  in.trace = &shared_trace();
  const json truth = shared_truth();
  in.truth = &truth;
  const std::string page = build_report(in);
  expect_every_section(page);
  expect_self_contained(page);
  EXPECT_TRUE(page.starts_with("<!DOCTYPE html>"));
  // Four wrench plots, squeeze fit and residuals, two slide plots, three projections: all with
  // data. A trace file has no recognition: that one panel says so.
  EXPECT_EQ(count(page, "class=\"plot\""), 4U + 2U + 2U + 3U);
  EXPECT_EQ(count(page, "class=\"plot empty\""), 1U);
  EXPECT_NE(page.find("no recognition result"), std::string::npos);
  EXPECT_EQ(page.find("nan"), std::string::npos);
  // The numbers are the estimation's own: the table holds estimate_trace's mass at its precision,
  // the slide plot its μ_s line, and the truth beside them.
  const est::Estimate e = est::estimate_trace(shared_trace(), kTrace.string());
  ASSERT_TRUE(e.mass);
  const auto mass = with_spread(e.mass->value, e.mass->std);
  ASSERT_TRUE(mass);
  EXPECT_NE(page.find(*mass), std::string::npos) << *mass;
  ASSERT_TRUE(e.friction && e.friction->mu_s);
  EXPECT_NE(page.find("μ_s "), std::string::npos);
  EXPECT_NE(page.find("<th>truth</th>"), std::string::npos);
  EXPECT_NE(page.find("0.2802"), std::string::npos);  // the truth file's mass
  EXPECT_NE(page.find("pad + object model"), std::string::npos);
  EXPECT_NE(page.find("COM truth"), std::string::npos);
}

TEST(RunReport, RunAnswerStringsAreEscapedAndRecognitionIsDrawn) {
  ReportInput in;
  in.name = "run 7";
  in.trace = &shared_trace();
  const json run = {
      {"trace", "run 7"},
      {"run_id", 7},
      {"label", "<script>alert('x')</script>"},
      {"status", "aborted\" onmouseover=\"x"},
      {"reason", "gripper <fault> & more"},
      {"started", "2026-12-13T10:00:00Z"},
      {"ended", nullptr},
      {"capture", nullptr},
      {"mass", {{"value", 0.28}, {"std", 0.001}}},
      {"com", nullptr},
      {"pad", nullptr},
      {"stiffness", nullptr},
      {"friction", nullptr},
      {"warnings", {"<b>bold</b> warning"}},
      {"recognition",
       {{"label", "denkmit<m>"},
        {"probability", 0.9},
        {"unknown", false},
        {"candidates",
         {{{"label", "denkmit<m>"}, {"probability", 0.9}},
          {{"label", "balea"}, {"probability", 0.1}}}},
        {"open_set", {{"nearest", "denkmit<m>"}, {"distance2", 1.3}, {"bound2", 16.3}}}}}};
  in.run = &run;
  const std::string page = build_report(in);
  expect_every_section(page);
  expect_self_contained(page);
  EXPECT_EQ(page.find("<script>alert"), std::string::npos);
  EXPECT_NE(page.find("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(page.find("gripper &lt;fault&gt; &amp; more"), std::string::npos);
  EXPECT_NE(page.find("&lt;b&gt;bold&lt;/b&gt; warning"), std::string::npos);
  EXPECT_EQ(page.find("onmouseover=\"x"), std::string::npos);
  EXPECT_NE(page.find("denkmit&lt;m&gt;"), std::string::npos);
  EXPECT_EQ(count(page, "class=\"plot bars\""), 1U);
  // palpad's stored estimate is the table's: its mass, not the re-estimation's.
  EXPECT_NE(page.find("0.2800 ± 0.0010"), std::string::npos);
  EXPECT_NE(page.find("palpad&#39;s stored result"), std::string::npos);
}

TEST(RunReport, NoTraceStillHasEverySectionSayingNoData) {
  ReportInput in;
  in.name = "run 9";
  const json run{{"garbage", true}};  // not the run shape: the estimate cannot be read
  in.run = &run;
  const std::string page = build_report(in);
  expect_every_section(page);
  EXPECT_EQ(count(page, "class=\"plot\""), 0U);
  EXPECT_GE(count(page, "no data"), 4U);
  EXPECT_NE(page.find("could not be read"), std::string::npos);
}

TEST(RunReport, EmptyAndPartialTracesSayNoData) {
  est::Trace empty;  // a header and nothing else
  ReportInput in;
  in.name = "empty";
  in.trace = &empty;
  std::string page = build_report(in);
  expect_every_section(page);
  EXPECT_EQ(count(page, "class=\"plot\""), 0U);
  EXPECT_EQ(page.find("nan"), std::string::npos);

  // The contact phase alone: wrenches, nothing else; an empty phase in between.
  est::Trace partial;
  for (const auto& s : shared_trace().samples) {
    if (s.phase == est::Phase::kContact) {
      partial.samples.push_back(s);
    }
  }
  ASSERT_FALSE(partial.samples.empty());
  for (const auto kind : {est::EventKind::kPhaseStart, est::EventKind::kPhaseEnd}) {
    est::Event e;
    e.kind = kind;
    e.phase = est::Phase::kSlide;
    e.t = partial.samples.back().t;
    e.sample_index = partial.samples.size();
    partial.events.push_back(e);
  }
  in.trace = &partial;
  page = build_report(in);
  expect_every_section(page);
  EXPECT_EQ(count(page, "class=\"plot\""), 4U);  // the four wrench plots
  EXPECT_NE(page.find("no data: no slide phase"), std::string::npos);
  EXPECT_NE(page.find("no data: no rotate poses"), std::string::npos);
  EXPECT_EQ(page.find("nan"), std::string::npos);
}

// A centred ball: its COM is noise about the grasp origin, with no direction to draw; a COM far
// from the origin (denkmit_m) has one.
TEST(RunReport, ComDirectionOnlyWhereTheComIsOffTheOrigin) {
  const fs::path ball =
      fs::path(PALPA_TEST_DATA_DIR) / "traces" / "ycb_054_softball.palpa.s115.jsonl";
  std::ifstream file(ball);
  auto trace = est::read_trace(file);
  ASSERT_TRUE(trace) << trace.error().message;
  ReportInput in;
  in.name = ball.string();
  in.trace = &*trace;
  const std::string page = build_report(in);
  EXPECT_NE(page.find("no direction drawn"), std::string::npos);
  EXPECT_EQ(page.find("COM estimate</text>"), std::string::npos);
  in.trace = &shared_trace();
  const std::string off = build_report(in);
  EXPECT_EQ(off.find("no direction drawn"), std::string::npos);
  EXPECT_EQ(count(off, "COM estimate</text>"), 3U);  // the legend of each projection
}

TEST(RunReport, HostileTraceHeaderIsEscaped) {
  est::Trace t = shared_trace();
  t.header.label = "</td><script>x</script>";
  t.header.source = "a & b <c>";
  ReportInput in;
  in.name = "<name>";
  in.trace = &t;
  const std::string page = build_report(in);
  expect_self_contained(page);
  EXPECT_NE(page.find("&lt;/td&gt;&lt;script&gt;x&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(page.find("a &amp; b &lt;c&gt;"), std::string::npos);
  EXPECT_NE(page.find("<title>palpa report: &lt;name&gt;</title>"), std::string::npos);
}

}  // namespace
}  // namespace palpactl
