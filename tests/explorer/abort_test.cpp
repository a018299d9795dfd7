// Aborts outside the rotate motion (gripper fault mid-squeeze, force limits, a request holding
// the grip) and what start() refuses.
#include "abort_support.hpp"
#include "config/config.hpp"
#include "daemon/explorer/safety.hpp"

namespace palpa::daemon::explorer::test {
namespace {

using estimation::EventKind;

TEST(ExplorerAbort, GripperFaultMidSqueeze) {
  Fixture f;
  ASSERT_TRUE(f.h.explorer.start({std::nullopt, {Phase::kContact, Phase::kSqueeze}}).ok());
  ASSERT_TRUE(f.h.run_until(
      [&] {
        const auto& s = f.h.explorer.trace().samples;
        return !s.empty() && s.back().phase == Phase::kSqueeze && s.back().step >= 2;
      },
      150.0));
  f.h.tamper = [](CycleInput& in) { in.gripper.fault = true; };
  f.h.cycle();
  expect_safe_abort(f.h, "gripper fault", Phase::kSqueeze);
  // Contact completed before: its part of the estimate stands (the tare and contact width).
  EXPECT_EQ(f.h.explorer.progress().completed, std::vector<Phase>{Phase::kContact});
}

TEST(ExplorerAbort, FingerForceAboveTheLimit) {
  const auto wc = quick_world("denkmit_er");
  ExplorerOptions o = quick_options(wc);
  o.limits.max_force = 6.0;  // below the rotate grip of 8 N
  Fixture f("denkmit_er", &o);
  ASSERT_TRUE(f.h.explorer.start({}).ok());
  cycle_until_stopped(f.h, 120.0);
  ASSERT_FALSE(f.h.explorer.running());
  // The grasp for rotating pushes the fingers past 6 N before the arm moves (the grasp is not
  // sampled: the phase's samples begin once the object is lifted).
  EXPECT_LE(f.h.last_input.fingers[0].wrench.head<3>().norm(), 6.5);
  expect_safe_abort(f.h, "force above limits.max_force", Phase::kRotate, false);
}

TEST(ExplorerAbort, MeasuredGripAboveTheMaximum) {
  Fixture f;
  ASSERT_TRUE(f.h.explorer.start({}).ok());
  ASSERT_TRUE(until_rotating(f.h));
  f.h.tamper = [&](CycleInput& in) { in.gripper.force = f.options.limits.max_grip_force + 0.5; };
  f.h.cycle();
  expect_safe_abort(f.h, "grip force above limits.max_grip_force", Phase::kRotate);
}

// Issue 16: the FRI command guard's stop ends the run in the very cycle it is first seen, whatever
// else that cycle says (the joints keep commanding here).
TEST(ExplorerAbort, AGuardStopAbortsInTheCycleItIsSeen) {
  Fixture f;
  ASSERT_TRUE(f.h.explorer.start({}).ok());
  ASSERT_TRUE(until_rotating(f.h));
  f.h.tamper = [](CycleInput& in) { in.guard_stopped = true; };
  f.h.cycle();
  expect_safe_abort(f.h, kGuardStopReason, Phase::kRotate);
}

TEST(ExplorerAbort, RequestHoldsTheGripByDefault) {
  Fixture f;
  ASSERT_TRUE(f.h.explorer.start({}).ok());
  ASSERT_TRUE(until_rotating(f.h));
  f.h.explorer.abort("SIGTERM");
  f.h.cycle();
  EXPECT_EQ(f.h.port.last().kind, GripperCommandKind::kStop);
  expect_safe_abort(f.h, "SIGTERM", Phase::kRotate);
  EXPECT_GT(f.h.world.gripper().force(), 1.0);  // still holding the object
}

TEST(ExplorerStart, RefusedWhileRunningAndForBadPhaseLists) {
  Fixture f;
  ASSERT_TRUE(f.h.explorer.start({}).ok());
  auto again = f.h.explorer.start({});
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.error().message.find("already"), std::string::npos);
  f.h.explorer.abort("test");
  f.h.cycle();
  ASSERT_FALSE(f.h.explorer.running());

  const std::vector<std::vector<Phase>> bad{
      {Phase::kRotate},                           // no approach first
      {Phase::kContact, Phase::kContact},         // twice
      {Phase::kSqueeze, Phase::kContact},         // approach not first
      {Phase::kContact, Phase::kPadCalibration},  // two approaches
      {Phase::kContact, Phase::kRotate, Phase::kSlide, Phase::kSqueeze, Phase::kSlide,
       Phase::kRotate}};
  for (const auto& phases : bad) {
    auto s = f.h.explorer.start({std::nullopt, phases});
    EXPECT_FALSE(s.ok()) << phases.size();
    EXPECT_FALSE(f.h.explorer.running());
  }
  EXPECT_TRUE(f.h.explorer.start({std::nullopt, {Phase::kContact, Phase::kSqueeze}}).ok());
}

TEST(ExplorerStart, ArmPhasesNeedAnFriStateFirst) {
  const auto wc = quick_world("denkmit_er");
  Harness h(wc, quick_options(wc));
  auto s = h.explorer.start({});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("FRI"), std::string::npos);
  // Without the arm it can start, and it waits for commanding.
  ASSERT_TRUE(h.explorer.start({std::nullopt, {Phase::kContact}}).ok());
  h.tamper = [](CycleInput& in) { in.commanding = false; };
  h.cycle();
  EXPECT_TRUE(h.explorer.running());
  EXPECT_FALSE(h.last_output.joint_target);
  h.tamper = nullptr;
  ASSERT_TRUE(h.run_until_done(30.0));
  EXPECT_EQ(h.sink.status, RunStatus::kCompleted);
  EXPECT_EQ(h.explorer.progress().completed, std::vector<Phase>{Phase::kContact});
}

TEST(ExplorerStart, RefusesGripForcesAboveTheMaximum) {
  const auto wc = quick_world("denkmit_er");
  ExplorerOptions o = quick_options(wc);
  o.rotate_grip_force = o.limits.max_grip_force + 1.0;
  Harness h(wc, o);
  h.cycle();
  EXPECT_FALSE(h.explorer.start({}).ok());
}

TEST(ExplorerOptionsFromConfig, MapsTheLimitsToolAndExplorerSections) {
  Config c;
  c.limits.max_grip_force = 12.0;
  c.limits.joint_speed_limit.fill(0.3);
  c.tool.R_f_g = {0, 0, 1, -1, 0, 0, 0, -1, 0};
  c.tool.d_offset = -0.008;
  c.explorer.phases = {Phase::kPadCalibration, Phase::kSlide};
  c.explorer.on_abort = AbortAction::kOpen;
  c.explorer.max_finger_age_ms = 40;
  c.explorer.rotate_tilt_deg = 30.0;
  c.explorer.grasp_offset = {0.0, 0.0, 0.2};
  c.explorer.slide_speeds = {0.002};
  c.explorer.pad_k = 4.0e6;
  c.explorer.pad_n = 2.0;
  c.explorer.com_std_bound = 0.003;
  const ExplorerOptions o = options_from_config(c);
  EXPECT_EQ(o.phases, (std::vector<Phase>{Phase::kPadCalibration, Phase::kSlide}));
  EXPECT_EQ(o.limits.max_grip_force, 12.0);
  EXPECT_EQ(o.limits.joint_speed_limit, 0.3);
  EXPECT_EQ(o.rotation_flange_grasp, (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished());
  EXPECT_EQ(o.d_offset, -0.008);
  EXPECT_EQ(o.on_abort, AbortAction::kOpen);
  EXPECT_DOUBLE_EQ(o.limits.max_finger_age, 0.040);
  EXPECT_NEAR(o.poses.tilt, 30.0 * 3.14159265358979 / 180.0, 1e-12);
  EXPECT_EQ(o.poses.grasp_offset, Eigen::Vector3d(0.0, 0.0, 0.2));
  EXPECT_EQ(o.slide_speeds, std::vector<double>{0.002});
  ASSERT_TRUE(o.pad);
  EXPECT_EQ(o.pad->k, 4.0e6);
  EXPECT_EQ(o.pad->model, "quadratic");
  EXPECT_EQ(o.estimation.mass_com.com_std_bound, 0.003);
  c.explorer.pad_k.reset();
  EXPECT_FALSE(options_from_config(c).pad);
}
}  // namespace
}  // namespace palpa::daemon::explorer::test
