// Full explorations against the in-process world: every phase runs, the safety figures hold, and
// the estimation of the recorded trace finds the catalog's truth (issue 8's bounds: mass 2 %,
// stiffness 5 %, μ_s and μ_k within 0.05).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "daemon/explorer/run_estimate.hpp"
#include "estimation/pose_set.hpp"
#include "sim_harness.hpp"

namespace palpa::daemon::explorer::test {
namespace {

using estimation::EventKind;

std::size_t count(const std::vector<EventKind>& kinds, EventKind k) {
  return static_cast<std::size_t>(std::count(kinds.begin(), kinds.end(), k));
}

TEST(ExplorerFullRun, AllPhasesOfACatalogObjectGiveItsTruth) {
  auto wc = world_config_for("denkmit_m", 11);
  wc.initial_width = wc.object.width - wc.d_offset + 2e-3;  // 2 mm of free air before contact
  ExplorerOptions options = options_for(wc);
  Harness h(wc, options);
  h.cycle();  // the explorer needs one FRI state to plan the motions
  ASSERT_TRUE(h.explorer.start({"denkmit_m", {}}).ok());
  ASSERT_TRUE(h.run_until_done(200.0)) << "the run did not end";
  const auto& events = h.explorer.trace().events;
  ASSERT_EQ(h.sink.status, RunStatus::kCompleted)
      << (events.back().reason ? *events.back().reason : "") << " in "
      << (events.back().phase ? estimation::to_string(*events.back().phase) : "-") << " step "
      << events.back().step.value_or(-1) << " at t " << events.back().t;
  EXPECT_EQ(h.sink.finished_calls, 1u);
  const std::vector<Phase> expected{Phase::kContact, Phase::kRotate, Phase::kSqueeze,
                                    Phase::kSlide};
  EXPECT_EQ(h.sink.ended, expected);
  EXPECT_EQ(h.explorer.progress().completed, expected);
  EXPECT_DOUBLE_EQ(h.explorer.progress().fraction, 1.0);
  EXPECT_TRUE(h.sink.fraction_monotonic);
  // Progress::steps (palpactl's "step k/n"): every hold counted, none past the count.
  EXPECT_TRUE(h.sink.hold_within_steps);
  const auto at = [](Phase p) { return static_cast<std::size_t>(p); };
  EXPECT_EQ(h.sink.max_steps[at(Phase::kContact)], 1);
  EXPECT_EQ(h.sink.max_hold[at(Phase::kContact)], 1);
  EXPECT_GT(h.sink.max_steps[at(Phase::kRotate)], 1);
  EXPECT_EQ(h.sink.max_hold[at(Phase::kRotate)], h.sink.max_steps[at(Phase::kRotate)]);
  EXPECT_EQ(h.sink.max_steps[at(Phase::kSqueeze)], options.squeeze_steps + 1);
  EXPECT_GT(h.sink.max_hold[at(Phase::kSqueeze)], 1);
  EXPECT_EQ(h.sink.max_steps[at(Phase::kSlide)], static_cast<int>(options.slide_speeds.size()));
  EXPECT_EQ(h.sink.max_hold[at(Phase::kSlide)], h.sink.max_steps[at(Phase::kSlide)]);

  // Safety figures: no joint target moved faster than the speed limit, the grip stayed below the
  // configured maximum.
  EXPECT_LE(h.max_target_step, options.limits.joint_speed_limit * h.period * (1.0 + 1e-9));
  EXPECT_LE(h.max_grip, options.limits.max_grip_force);

  const estimation::Trace& trace = h.explorer.trace();
  std::printf("run of %.1f s (run clock), %zu samples, %zu events\n", trace.samples.back().t,
              trace.samples.size(), trace.events.size());
  EXPECT_EQ(trace.samples.size(), h.sink.samples);
  EXPECT_EQ(trace.events.size(), h.sink.event_kinds.size());
  EXPECT_EQ(count(h.sink.event_kinds, EventKind::kPhaseStart), 4u);
  EXPECT_EQ(count(h.sink.event_kinds, EventKind::kPhaseEnd), 4u);
  EXPECT_EQ(count(h.sink.event_kinds, EventKind::kContact), 1u);
  EXPECT_EQ(count(h.sink.event_kinds, EventKind::kStop), options.slide_speeds.size());
  EXPECT_EQ(count(h.sink.event_kinds, EventKind::kAbort), 0u);
  for (std::size_t i = 1; i < trace.samples.size(); ++i) {
    ASSERT_GE(trace.samples[i].t, trace.samples[i - 1].t);
  }
  // PALPA_TRACE_OUT=<file> keeps the run's trace, to look at it or to replay its estimation.
  if (const char* out = std::getenv("PALPA_TRACE_OUT")) {
    std::ofstream file(out);
    EXPECT_TRUE(estimation::write_trace(file, trace).ok()) << out;
  }
  const estimation::Estimate e =
      estimate_run(h.explorer.completed_trace(), options, h.explorer.plan_warnings(),
                   h.explorer.trace().header.label.value_or("run"));
  h.explorer.set_estimate(e);
  for (const auto& w : e.warnings) {
    std::printf("warning: %s\n", w.c_str());
  }
  const auto& truth = wc.object;
  ASSERT_TRUE(e.mass);
  std::printf("mass %.4f kg (truth %.4f)\n", e.mass->value, truth.mass);
  EXPECT_NEAR(e.mass->value, truth.mass, 0.02 * truth.mass);
  ASSERT_TRUE(e.stiffness && e.stiffness->k);
  std::printf("stiffness %.1f N/m (truth %.1f)\n", *e.stiffness->k, truth.stiffness.k);
  EXPECT_NEAR(*e.stiffness->k, truth.stiffness.k, 0.05 * truth.stiffness.k);
  ASSERT_TRUE(e.friction && e.friction->mu_s && e.friction->mu_k);
  std::printf("mu_s %.3f (truth %.3f), mu_k %.3f (truth %.3f)\n", *e.friction->mu_s,
              truth.friction.mu_s, *e.friction->mu_k, truth.friction.mu_k);
  EXPECT_NEAR(*e.friction->mu_s, truth.friction.mu_s, 0.05);
  EXPECT_NEAR(*e.friction->mu_k, truth.friction.mu_k, 0.05);
  // The estimate is part of the progress once handed in.
  ASSERT_TRUE(h.explorer.progress().estimate);
  EXPECT_DOUBLE_EQ(h.explorer.progress().estimate->mass->value, e.mass->value);
}

// The daemon takes the completed trace's view at a phase end on the cycle's thread and builds the
// trace on its worker while the run goes on: what it builds is the trace as it was when the view
// was taken, however many cycles came in between.
TEST(ExplorerFullRun, ACompletedTraceViewBuildsTheTraceOfItsMoment) {
  auto wc = world_config_for("denkmit_m", 12);
  ExplorerOptions options = options_for(wc);
  Harness h(wc, options);
  h.cycle();
  ASSERT_TRUE(h.explorer.start({"denkmit_m", {}}).ok());
  ASSERT_TRUE(h.run_until([&] { return h.sink.ended.size() >= 1; }, 100.0)) << "no phase ended";
  const Explorer::CompletedTraceView view = h.explorer.completed_trace_view();
  const estimation::Trace then = h.explorer.completed_trace();
  const std::size_t samples_then = h.explorer.trace().samples.size();
  ASSERT_GT(then.samples.size(), 0u);
  ASSERT_TRUE(h.run_until([&] { return h.sink.ended.size() >= 2; }, 150.0))
      << "no second phase ended";
  ASSERT_GT(h.explorer.trace().samples.size(), samples_then);
  const estimation::Trace built = view.build();
  const estimation::Trace now = h.explorer.completed_trace();
  ASSERT_EQ(built.samples.size(), then.samples.size());
  EXPECT_GT(now.samples.size(), built.samples.size());
  for (std::size_t i = 0; i < built.samples.size(); ++i) {
    ASSERT_EQ(built.samples[i].t, then.samples[i].t) << "sample " << i;
    ASSERT_EQ(built.samples[i].phase, then.samples[i].phase) << "sample " << i;
    ASSERT_EQ(built.samples[i].f1, then.samples[i].f1) << "sample " << i;
  }
  ASSERT_EQ(built.events.size(), then.events.size());
  for (std::size_t i = 0; i < built.events.size(); ++i) {
    EXPECT_EQ(built.events[i].kind, then.events[i].kind) << "event " << i;
    EXPECT_EQ(built.events[i].sample_index, then.events[i].sample_index) << "event " << i;
  }
  h.explorer.abort("test over");
}

// explorer.rotate_poses: thesis (options.poses.pose_set): the run's rotate phase turns the object
// through the thesis's 0–10° arc, so its trace is a thesis-pose exploration (pose_set.hpp) on which
// the thesis baseline is compared.
TEST(ExplorerFullRun, ThesisPosesGiveAThesisPoseTrace) {
  auto wc = world_config_for("denkmit_m", 13);
  ExplorerOptions options = options_for(wc);
  options.poses.pose_set = estimation::PoseSet::kThesis;
  options.phases = {Phase::kContact, Phase::kRotate};
  Harness h(wc, options);
  h.cycle();
  ASSERT_TRUE(h.explorer.start({"denkmit_m", {}}).ok());
  ASSERT_TRUE(h.run_until_done(200.0)) << "the run did not end";
  ASSERT_EQ(h.sink.status, RunStatus::kCompleted);
  const estimation::Trace& trace = h.explorer.trace();
  EXPECT_EQ(estimation::pose_set_of(trace), estimation::PoseSet::kThesis);
  EXPECT_EQ(h.sink.max_steps[static_cast<std::size_t>(Phase::kRotate)],
            static_cast<int>(estimation::kThesisTiltsDeg.size()));
}

}  // namespace
}  // namespace palpa::daemon::explorer::test
