// The run report's SVG writer: escaping, axis ranges on degenerate data, non-finite points skipped,
// "no data" panels.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tools/palpactl/svg_plot.hpp"

namespace palpactl::svg {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

TEST(SvgEscape, EveryMarkupCharacter) {
  EXPECT_EQ(escape("a<b>&\"c\"'d'"), "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;");
  EXPECT_EQ(escape("μ_s ± 0.1"), "μ_s ± 0.1");  // UTF-8 passes through
  EXPECT_EQ(escape(std::string("a\0b\x1b", 4)),
            "a\xEF\xBF\xBD"
            "b\xEF\xBF\xBD");
  EXPECT_EQ(escape("tab\tand\nnewline"), "tab\tand\nnewline");
  EXPECT_EQ(escape(""), "");
}

TEST(SvgEscape, TitlesLabelsAndLegendsAreEscaped) {
  Plot plot("<script>alert(1)</script>", "x & y", "\"y\"");
  plot.add(Series{.name = "<b>", .x = {0.0, 1.0}, .y = {0.0, 1.0}});
  plot.add(Band{.x0 = 0.0, .x1 = 0.5, .label = "</svg>"});
  plot.add(HLine{.y = 0.5, .label = "a'b"});
  plot.add(Note{.x = 0.5, .y = 0.5, .text = "<i>"});
  const std::string svg = plot.render(400, 300);
  EXPECT_EQ(svg.find("<script"), std::string::npos);
  EXPECT_EQ(svg.find("<b>"), std::string::npos);
  EXPECT_EQ(svg.find("<i>"), std::string::npos);
  EXPECT_NE(svg.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(svg.find("x &amp; y"), std::string::npos);
  EXPECT_NE(svg.find("&quot;y&quot;"), std::string::npos);
  EXPECT_NE(svg.find("&lt;/svg&gt;"), std::string::npos);
  EXPECT_NE(svg.find("a&#39;b"), std::string::npos);
  // One outer <svg> and the nested plot area: the band's "</svg>" did not close either.
  EXPECT_EQ(count(svg, "<svg"), 2U);
  EXPECT_EQ(count(svg, "</svg>"), 2U);
}

TEST(SvgRange, OnePointGetsAnAxisAroundIt) {
  const auto r = data_range({3.0});
  ASSERT_TRUE(r);
  EXPECT_LT(r->lo, 3.0);
  EXPECT_GT(r->hi, 3.0);
  EXPECT_DOUBLE_EQ(0.5 * (r->lo + r->hi), 3.0);
}

TEST(SvgRange, AllEqualValuesAndZero) {
  const auto r = data_range({0.0, 0.0, 0.0});
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->lo, -0.5);
  EXPECT_DOUBLE_EQ(r->hi, 0.5);
  const auto big = data_range({5.3e6, 5.3e6});
  ASSERT_TRUE(big);
  EXPECT_NEAR(big->hi - big->lo, 0.1 * 5.3e6, 1.0);  // ± 5 % of the value
}

TEST(SvgRange, NonFiniteValuesAreSkipped) {
  const auto r = data_range({kNan, 1.0, kInf, 3.0, -kInf});
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->lo, 1.0 - 0.1);
  EXPECT_DOUBLE_EQ(r->hi, 3.0 + 0.1);
  EXPECT_FALSE(data_range({kNan, kInf}));
  EXPECT_FALSE(data_range({}));
}

TEST(SvgTicks, NiceStepsInsideTheRange) {
  const auto t = ticks({0.0, 1.0}, 5);
  ASSERT_EQ(t.size(), 6U);
  EXPECT_DOUBLE_EQ(t.front(), 0.0);
  EXPECT_DOUBLE_EQ(t.back(), 1.0);
  EXPECT_EQ(tick_text(t[3], t[1] - t[0]), "0.6");
  EXPECT_EQ(tick_text(-0.0, 0.1), "0.0");
  EXPECT_EQ(tick_text(kNan, 1.0), "n/a");
  for (const double v : ticks({-1.15, 1.15})) {
    EXPECT_GE(v, -1.15);
    EXPECT_LE(v, 1.15);
  }
  // A degenerate or non-finite range still gives one tick, not a loop without end.
  EXPECT_EQ(ticks({2.0, 2.0}).size(), 1U);
  EXPECT_EQ(ticks({kNan, 1.0}).size(), 1U);
  EXPECT_LE(ticks({0.0, 1e300}).size(), 50U);
}

TEST(SvgPlot, NanPointsBreakTheLineAndAreNotDrawn) {
  Plot plot("t", "x", "y");
  plot.add(Series{.name = "s", .x = {0.0, 1.0, 2.0, 3.0, 4.0}, .y = {1.0, 2.0, kNan, 3.0, 4.0}});
  const std::string svg = plot.render(400, 300);
  EXPECT_EQ(count(svg, "<polyline"), 2U);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

TEST(SvgPlot, OnePointAndAllEqualPointsRender) {
  Plot one("one", "x", "y");
  one.add(Series{.name = "p", .x = {2.0}, .y = {5.0}, .mark = Mark::kDots});
  const std::string a = one.render(400, 300);
  EXPECT_EQ(count(a, "<circle"), 1U);
  EXPECT_EQ(a.find("no data"), std::string::npos);
  Plot flat("flat", "x", "y");
  flat.add(Series{.name = "p", .x = {1.0, 1.0, 1.0}, .y = {7.0, 7.0, 7.0}, .mark = Mark::kDots});
  const std::string b = flat.render(400, 300);
  EXPECT_EQ(count(b, "<circle"), 3U);
  EXPECT_EQ(b.find("nan"), std::string::npos);
}

TEST(SvgPlot, NothingFiniteSaysNoData) {
  Plot plot("empty <plot>", "x", "y");
  EXPECT_FALSE(plot.has_data());
  EXPECT_NE(plot.render(400, 300).find("no data"), std::string::npos);
  plot.add(Series{.name = "s", .x = {kNan, 1.0}, .y = {1.0, kInf}});
  EXPECT_FALSE(plot.has_data());
  plot.set_empty_text("no squeeze & no slide");
  const std::string svg = plot.render(400, 300);
  EXPECT_NE(svg.find("no squeeze &amp; no slide"), std::string::npos);
  EXPECT_NE(svg.find("empty &lt;plot&gt;"), std::string::npos);
}

TEST(SvgPlot, MismatchedSeriesLengthsUseTheShorter) {
  Plot plot("t", "x", "y");
  plot.add(Series{.name = "s", .x = {0.0, 1.0, 2.0}, .y = {1.0}, .mark = Mark::kDots});
  EXPECT_EQ(count(plot.render(400, 300), "<circle"), 1U);
}

TEST(SvgBars, ProbabilitiesAndHostileLabels) {
  const std::string svg = bar_chart("p", {{"denkmit_m", 0.9}, {"<x>", kNan}, {"over", 7.0}}, 600);
  EXPECT_NE(svg.find("denkmit_m"), std::string::npos);
  EXPECT_NE(svg.find("&lt;x&gt;"), std::string::npos);
  EXPECT_NE(svg.find("n/a"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_NE(bar_chart("p", {}, 600).find("no data"), std::string::npos);
}

}  // namespace
}  // namespace palpactl::svg
