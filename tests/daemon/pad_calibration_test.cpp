// The pad calibration workflow's pure part (daemon/exploration/pad_calibration.hpp): which pad a
// run uses and what it says about it, the rigidity judgement of a calibration run on synthetic
// closing steps (a rigid object, compliant ones), the run note's pad read back, the status
// section's age.
#include "daemon/exploration/pad_calibration.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "estimation/pad_model.hpp"
#include "estimation/stiffness.hpp"

namespace palpa::daemon {
namespace {

using estimation::Phase;
using estimation::StepMean;
using nlohmann::json;

ExplorerConfig configured() {
  ExplorerConfig c;
  c.pad_k = 4.0e6;
  c.pad_n = 2.0;
  c.pad_k_rel_std = 0.2;
  return c;
}

store::PadCalibration stored_calibration() {
  store::PadCalibration c;
  c.id = 3;
  c.run_id = 12;
  c.created = "2026-12-24T10:00:00.000Z";
  c.pad.model = "quadratic";
  c.pad.k = 5.31e6;
  c.pad.n = 2.0;
  c.pad.std = 2.1e4;
  return c;
}

// Closing steps of a pad calibration: pads f = k·Δ² in series with an object of stiffness
// `object_k` (0: rigid), 10 steps of 0.125 mm from contact at 40 mm, forces solved by bisection.
std::vector<StepMean> closing_steps(double pad_k, double object_k) {
  std::vector<StepMean> steps;
  for (int i = 1; i <= 10; ++i) {
    const double closing = 1.25e-4 * i;
    double lo = 0.0;
    double hi = 1e3;
    for (int it = 0; it < 200; ++it) {
      const double f = 0.5 * (lo + hi);
      const double taken = std::sqrt(f / pad_k) + (object_k > 0.0 ? f / object_k : 0.0);
      (taken > closing ? hi : lo) = f;
    }
    StepMean s;
    s.width = 0.040 - closing;
    s.force = 0.5 * (lo + hi);
    s.force_var = 1e-6;
    s.samples = 300;
    steps.push_back(s);
  }
  return steps;
}

estimation::TraceEstimation calibration_estimation(double object_k) {
  estimation::TraceEstimation e;
  e.pad_steps = closing_steps(5.3e6, object_k);
  auto fit = estimation::fit_pad_model(e.pad_steps, estimation::Method::kPalpa, std::nullopt);
  EXPECT_TRUE(fit.ok()) << (fit ? "" : fit.error().message);
  if (fit) {
    e.pad_fit = *fit;
    e.estimate.pad = fit->pad;
  }
  return e;
}

TEST(PadCalibration, OnlyThePadCalibrationPhaseAloneIsACalibrationRun) {
  EXPECT_TRUE(is_pad_calibration_run({Phase::kPadCalibration}));
  EXPECT_FALSE(is_pad_calibration_run({Phase::kPadCalibration, Phase::kSqueeze}));
  EXPECT_FALSE(is_pad_calibration_run({Phase::kContact}));
  EXPECT_FALSE(is_pad_calibration_run({}));
}

TEST(PadCalibration, WithoutACalibrationARunUsesTheConfiguredPadWithItsUncertaintyAndSaysSo) {
  const RunPad pad = run_pad({Phase::kContact, Phase::kSqueeze}, configured(), std::nullopt);
  EXPECT_FALSE(pad.own_calibration);
  ASSERT_TRUE(pad.pad);
  EXPECT_EQ(pad.pad->k, 4.0e6);
  ASSERT_TRUE(pad.pad->std);
  EXPECT_DOUBLE_EQ(*pad.pad->std, 0.2 * 4.0e6);
  ASSERT_TRUE(pad.warning);
  EXPECT_EQ(*pad.warning,
            "no pad calibration: stiffness uses the configured explorer.pad_k (±20 %); palpactl "
            "calibrate pads measures the pads");
  json estimate = json::object();
  annotate_estimate_json(pad, estimate);
  EXPECT_TRUE(estimate.contains("pad_calibration"));
  EXPECT_TRUE(estimate["pad_calibration"].is_null());
  estimation::Estimate e;
  annotate_estimate(pad, e);
  EXPECT_EQ(e.warnings, std::vector<std::string>{*pad.warning});
}

TEST(PadCalibration, TheConfiguredPadsUncertaintyWidensTheStiffnessSpread) {
  // A linear object of 3418 N/m squeezed between the pads: the same steps, the header pad with the
  // configured 20 % against the estimator's 1 % for a pad without a std.
  std::vector<StepMean> steps;
  for (int i = 1; i <= 10; ++i) {
    const double f = 0.5 * i;
    StepMean s;
    s.width = 0.040 - std::sqrt(f / 5.3e6) - f / 3418.0;
    s.force = f;
    s.force_var = 1e-6;
    s.samples = 300;
    steps.push_back(s);
  }
  const RunPad pad = run_pad({Phase::kContact, Phase::kSqueeze}, configured(), std::nullopt);
  estimation::PadEstimate without_std = *pad.pad;
  without_std.std.reset();
  const auto wide =
      estimation::fit_stiffness(steps, *pad.pad, estimation::Method::kPalpa, std::nullopt);
  const auto narrow =
      estimation::fit_stiffness(steps, without_std, estimation::Method::kPalpa, std::nullopt);
  ASSERT_TRUE(wide.ok() && narrow.ok());
  ASSERT_TRUE(wide->estimate.std && narrow->estimate.std);
  EXPECT_GT(*wide->estimate.std, 5.0 * *narrow->estimate.std);
}

TEST(PadCalibration, AStoredCalibrationReplacesTheConfiguredPadAndIsNamed) {
  const RunPad pad = run_pad({}, configured(), stored_calibration());  // the configured phases
  ASSERT_TRUE(pad.pad);
  EXPECT_EQ(pad.pad->k, 5.31e6);
  EXPECT_EQ(pad.pad->std, 2.1e4);
  EXPECT_FALSE(pad.warning);
  json estimate = json::object();
  annotate_estimate_json(pad, estimate);
  EXPECT_EQ(estimate["pad_calibration"],
            (json{{"id", 3}, {"run_id", 12}, {"date", "2026-12-24T10:00:00.000Z"}}));
  estimation::Trace trace;
  apply_run_pad(pad, trace);
  ASSERT_TRUE(trace.header.pad);
  EXPECT_EQ(trace.header.pad->k, 5.31e6);
}

TEST(PadCalibration, ARunWithItsOwnCalibrationPhaseUsesItsOwnFit) {
  const RunPad pad =
      run_pad({Phase::kPadCalibration, Phase::kSqueeze}, configured(), stored_calibration());
  EXPECT_TRUE(pad.own_calibration);
  EXPECT_FALSE(pad.warning);
  estimation::Trace trace;
  apply_run_pad(pad, trace);
  EXPECT_FALSE(trace.header.pad);
  json estimate = json::object();
  annotate_estimate_json(pad, estimate);
  EXPECT_FALSE(estimate.contains("pad_calibration"));
}

TEST(PadCalibration, TheRunNotesPadReadsBackAndAnOldNoteIsALegacyRun) {
  const RunPad pad = run_pad({Phase::kContact}, configured(), stored_calibration());
  // Through text, as the capture holds it.
  const json note = json::parse(to_note_json(pad).dump());
  auto back = run_pad_from_note(note, configured());
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_TRUE(back->pad && back->calibration);
  EXPECT_EQ(back->pad->k, pad.pad->k);
  EXPECT_EQ(back->pad->std, pad.pad->std);
  EXPECT_EQ(calibration_ref(back->calibration), calibration_ref(pad.calibration));
  EXPECT_FALSE(back->legacy);

  auto legacy = run_pad_from_note(json(), configured());
  ASSERT_TRUE(legacy.ok());
  EXPECT_TRUE(legacy->legacy);
  ASSERT_TRUE(legacy->pad);
  EXPECT_FALSE(legacy->pad->std);  // as palpad estimated before it kept calibrations
  json estimate = json::object();
  annotate_estimate_json(*legacy, estimate);
  EXPECT_FALSE(estimate.contains("pad_calibration"));
  EXPECT_TRUE(to_note_json(*legacy).is_null());

  EXPECT_FALSE(run_pad_from_note(json("pad"), configured()).ok());
  EXPECT_FALSE(run_pad_from_note(json{{"pad", {{"model", "quadratic"}, {"k", -1.0}, {"n", 2.0}}}},
                                 configured())
                   .ok());
}

TEST(PadCalibration, ARigidObjectGivesAValidCalibration) {
  const auto verdict = judge_calibration(calibration_estimation(0.0), 7, 1e5);
  ASSERT_TRUE(verdict.record);
  EXPECT_FALSE(verdict.refusal) << *verdict.refusal;
  EXPECT_TRUE(verdict.record->valid);
  EXPECT_EQ(verdict.record->run_id, 7);
  EXPECT_NEAR(verdict.record->pad.k, 5.3e6, 5.3e6 * 1e-3);
}

TEST(PadCalibration, ACompliantObjectIsRefusedNamingTheMeasuredFigure) {
  // The stiffest compliant object of the catalog (8000 N/m), and a foam (350 N/m).
  for (double object_k : {8000.0, 350.0}) {
    const auto verdict = judge_calibration(calibration_estimation(object_k), 7, 1e5);
    ASSERT_TRUE(verdict.refusal) << object_k;
    ASSERT_TRUE(verdict.record);
    EXPECT_FALSE(verdict.record->valid);
    EXPECT_EQ(verdict.record->reason, verdict.refusal);
    const std::string& reason = *verdict.refusal;
    EXPECT_EQ(reason.rfind("pad calibration refused: the object is not rigid: ", 0), 0U) << reason;
    // The series stiffness it measured, to 3 digits.
    char figure[32];
    std::snprintf(figure, sizeof figure, "%.3g N/m", object_k);
    EXPECT_NE(reason.find(std::string("a stiffness of ") + figure), std::string::npos) << reason;
  }
}

TEST(PadCalibration, NoPadFitIsAFailureWithoutARecord) {
  estimation::TraceEstimation e;
  e.estimate.warnings = {"pad_calibration: fewer than 4 steps in contact"};
  const auto verdict = judge_calibration(e, 7, 1e5);
  EXPECT_FALSE(verdict.record);
  ASSERT_TRUE(verdict.refusal);
  EXPECT_NE(verdict.refusal->find("fewer than 4 steps in contact"), std::string::npos);
}

TEST(PadCalibration, TheStatusSectionGivesTheCalibrationInUseAndItsAge) {
  using std::chrono::system_clock;
  const auto created = system_clock::from_time_t(1798106400);  // 2026-12-24T10:00:00Z
  store::PadCalibration c = stored_calibration();
  const auto age = age_seconds(c.created, created + std::chrono::seconds(7265));
  ASSERT_TRUE(age);
  EXPECT_DOUBLE_EQ(*age, 7265.0);
  const json s = calibration_status(c, configured(), created + std::chrono::seconds(7265));
  EXPECT_EQ(s["in_use"]["id"], 3);
  EXPECT_EQ(s["in_use"]["run_id"], 12);
  EXPECT_EQ(s["in_use"]["age_s"], 7265.0);
  EXPECT_EQ(s["in_use"]["pad"]["k"], 5.31e6);
  const json none = calibration_status(std::nullopt, configured(), created);
  EXPECT_TRUE(none["in_use"].is_null());
  EXPECT_EQ(none["configured"]["k"], 4.0e6);
  EXPECT_EQ(none["configured"]["rel_std"], 0.2);
  EXPECT_FALSE(age_seconds("yesterday", created));
}

}  // namespace
}  // namespace palpa::daemon
