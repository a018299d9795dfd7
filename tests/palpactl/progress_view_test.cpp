// palpactl explore's live view (tools/palpactl/progress_view.hpp) on the notification order palpad
// really sends: the issue-20 transcript had "[  3%] contact step 0" before "phase_start contact",
// "rotate step 4" after "phase_end rotate" and a last "[100%]  step 1" with no phase.
#include "tools/palpactl/progress_view.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace palpactl {
namespace {

using nlohmann::json;

// A progress notification; `steps` 0: not known yet (palpad sends null).
json progress(const json& phase, int step, double fraction, int steps = 0) {
  return {{"phase", phase},
          {"step", step},
          {"fraction", fraction},
          {"steps", steps > 0 ? json(steps) : json(nullptr)}};
}
json with_mass(json p, double mass, double std) {
  p["estimate"] = {{"mass", {{"value", mass}, {"std", std}}}, {"stiffness", nullptr}};
  return p;
}
json event(const char* kind, const char* phase) {
  return {{"event", kind}, {"phase", phase}};
}

// The late and stale snapshots palpad sends around two phases.
void feed(ProgressView& view) {
  const auto t0 = ProgressView::Clock::time_point{};
  const auto at = [t0](double s) {
    return t0 + std::chrono::duration_cast<ProgressView::Clock::duration>(
                    std::chrono::duration<double>(s));
  };
  view.show("progress", progress("contact", 0, 0.03, 1), at(0.0));  // before its phase_start
  view.show("phase", event("phase_start", "contact"), at(0.1));
  view.show("progress", progress("contact", 0, 0.10, 1), at(0.5));
  view.show("progress", progress("contact", 0, 0.10, 1), at(0.6));  // unchanged
  view.show("phase", event("phase_end", "contact"), at(1.0));
  view.show("progress", progress("contact", 0, 0.12, 1), at(1.1));  // after its phase_end
  view.show("phase", event("phase_start", "rotate"), at(1.2));
  view.show("progress", progress("rotate", 3, 0.49, 5), at(3.7));
  view.show("phase", event("phase_end", "rotate"), at(4.0));
  // The interim estimate's, after the phase's end.
  view.show("progress", with_mass(progress("rotate", 4, 0.49, 5), 0.28123, 0.0042), at(4.1));
  view.show("progress", progress(nullptr, 1, 1.0), at(4.2));  // after the run ended
  view.show("run", json{{"status", "finished"}}, at(4.3));    // not a view's notification
  view.end_line();
}

TEST(ProgressView, InAPipeEachPhasesProgressComesBetweenItsEventsOnce) {
  std::ostringstream out;
  ProgressView view(out, false);
  feed(view);
  EXPECT_EQ(out.str(),
            "  phase_start contact\n"
            "[ 10%] contact step 1/1\n"
            "  phase_end contact\n"
            "  phase_start rotate\n"
            "[ 49%] rotate step 4/5\n"
            "  phase_end rotate\n");
}

TEST(ProgressView, OnATerminalTheLineIsRewrittenWithTheElapsedTimeAndClosed) {
  std::ostringstream out;
  ProgressView view(out, true);
  feed(view);
  EXPECT_EQ(out.str(),
            "  phase_start contact\n"
            "\r[ 10%] contact step 1/1  0.4 s\x1b[K"
            "\r[ 10%] contact step 1/1  0.5 s\x1b[K\n"
            "  phase_end contact\n"
            "  phase_start rotate\n"
            "\r[ 49%] rotate step 4/5  2.5 s\x1b[K\n"
            "  phase_end rotate\n");
}

TEST(ProgressView, AnAbortIsShownWithItsReasonAndEndsThePhase) {
  std::ostringstream out;
  ProgressView view(out, false);
  const ProgressView::Clock::time_point t{};
  view.show("phase", event("phase_start", "slide"), t);
  view.show("phase",
            json{{"event", "abort"}, {"phase", "slide"}, {"reason", "FRI command guard stop"}}, t);
  view.show("progress", progress("slide", 2, 0.8), t);
  EXPECT_EQ(out.str(), "  phase_start slide\n  abort slide: FRI command guard stop\n");
}

// Before the run: what palpad waits for, one line per change, ending an open progress line.
TEST(ProgressView, WaitingForTheCellIsOneLinePerChange) {
  std::ostringstream out;
  ProgressView view(out, false);
  const auto t0 = ProgressView::Clock::time_point{};
  view.show("waiting", json{{"for", "gripper homing"}, {"waited_s", 0.0}}, t0);
  view.show("waiting", json{{"for", "finger2 biasing"}, {"waited_s", 1.2}}, t0);
  view.show("phase", event("phase_start", "contact"), t0);
  view.end_line();
  EXPECT_EQ(out.str(),
            "  waiting: gripper homing\u2026\n"
            "  waiting: finger2 biasing\u2026\n"
            "  phase_start contact\n");
}

// The estimates so far, at their spread's precision, once palpad has one; no step count before the
// phase's steps are known.
TEST(ProgressView, TheLineCarriesTheRunningEstimate) {
  std::ostringstream out;
  ProgressView view(out, false);
  const ProgressView::Clock::time_point t{};
  view.show("phase", event("phase_start", "pad_calibration"), t);
  view.show("progress", progress("pad_calibration", 0, 0.02), t);
  view.show("phase", event("phase_start", "squeeze"), t);
  json p = with_mass(progress("squeeze", 2, 0.6, 11), 0.28123, 0.0042);
  p["estimate"]["stiffness"] = {{"k", 3414.6}, {"std", 7.3318}};
  view.show("progress", p, t);
  p["step"] = 12;  // past the planned count (never sent): the count caps it
  view.show("progress", p, t);
  EXPECT_EQ(out.str(),
            "  phase_start pad_calibration\n"
            "[  2%] pad_calibration\n"
            "  phase_start squeeze\n"
            "[ 60%] squeeze step 3/11  mass 0.2812 \u00b1 0.0042 kg  k 3414.6 \u00b1 7.3\n"
            "[ 60%] squeeze step 11/11  mass 0.2812 \u00b1 0.0042 kg  k 3414.6 \u00b1 7.3\n");
}

}  // namespace
}  // namespace palpactl
