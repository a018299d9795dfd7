// The run report of `palpactl report` (cmd_report.cpp): one self-contained HTML page — inline SVG
// (svg_plot.hpp), no script, nothing fetched — with the run's header, its estimates beside the
// truth where there is one, and the plots of the estimation: the fingertip wrenches over time with
// the phases shaded, the squeeze steps with the pad and object fits and their residuals, the
// slide's F_t/F_n with μ_s and μ_k, the rotate poses' gravity directions with the COM, the
// recognition's probabilities. Every plotted number comes from estimate_trace_detailed, the call
// whose estimate is the result; every string from the trace or palpad is escaped.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <string>

#include "estimation/estimate_trace.hpp"
#include "estimation/trace.hpp"

namespace palpactl {

struct ReportInput {
  std::string name;                                 // "run 12" or the trace's path
  const palpa::estimation::Trace* trace = nullptr;  // null: the plots say there is no trace
  // palpad's `run` answer (interfaces.md "Result of … run"); null for a trace file, whose estimate
  // is then the one computed here.
  const nlohmann::json* run = nullptr;
  // A truth file (trace-v1.md "Ground truth"); null when there is none.
  const nlohmann::json* truth = nullptr;
  palpa::estimation::EstimationOptions options{};
};

// The id of every section a report has, in page order (tests check that each is present).
inline constexpr std::array<const char*, 7> kReportSections = {
    "header", "estimates", "wrenches", "squeeze", "slide", "rotate", "recognition"};

// The whole page. Never fails: what the input cannot show is said in its place.
std::string build_report(const ReportInput& input);

}  // namespace palpactl
