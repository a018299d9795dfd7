// plan_run (daemon/explorer/plan.hpp), the pure planning of a run: its refusals, the motions it
// plans from the latest joints, the pose planner's warnings it keeps; and estimate_run
// (run_estimate.hpp), which turns those warnings into the run's "pose planner: ..." warnings.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "daemon/explorer/plan.hpp"
#include "daemon/explorer/run_estimate.hpp"
#include "estimation/pose_planner.hpp"
#include "sim_harness.hpp"

namespace palpa::daemon::explorer::test {
namespace {

const std::vector<Phase> kAll{Phase::kContact, Phase::kRotate, Phase::kSqueeze, Phase::kSlide};

struct Planning {
  sim::WorldConfig world = world_config_for("denkmit_m");
  ExplorerOptions options = options_for(world);
  JointVector q0 = world.q0;  // the simulated arm's start pose
};

std::string error_of(const ExplorerOptions& o, const ExploreRequest& r,
                     const std::optional<JointVector>& q) {
  auto plan = plan_run(o, r, q);
  return plan ? std::string() : plan.error().message;
}

TEST(ExplorerPlan, RefusesBadPhaseLists) {
  Planning s;
  s.options.phases.clear();
  EXPECT_EQ(error_of(s.options, {}, s.q0), "the phase list is empty");
  EXPECT_EQ(error_of(s.options, {std::nullopt, {Phase::kContact, Phase::kSqueeze, Phase::kSqueeze}},
                     s.q0),
            "phase squeeze is listed twice");
  EXPECT_NE(error_of(s.options, {std::nullopt, {Phase::kRotate}}, s.q0)
                .find("the first phase must be contact"),
            std::string::npos);
  EXPECT_NE(error_of(s.options, {std::nullopt, {Phase::kContact, Phase::kPadCalibration}}, s.q0)
                .find("approaches the object and can only come first"),
            std::string::npos);
}

TEST(ExplorerPlan, RefusesOptionsThatBreakTheLimits) {
  Planning s;
  s.options.rotate_grip_force = s.options.limits.max_grip_force + 1.0;
  EXPECT_NE(
      error_of(s.options, {}, s.q0).find("rotate_grip_force must lie above the contact threshold"),
      std::string::npos);
  Planning t;
  t.options.slide_speeds.clear();
  EXPECT_NE(error_of(t.options, {}, t.q0).find("slide_speeds non-empty"), std::string::npos);
}

TEST(ExplorerPlan, TheArmsPhasesNeedTheJoints) {
  Planning s;
  EXPECT_NE(error_of(s.options, {std::nullopt, kAll}, std::nullopt).find("no FRI state yet"),
            std::string::npos);
  // Without rotate or slide the arm stays: no joints needed, nothing planned.
  auto plan = plan_run(s.options, {std::nullopt, {Phase::kContact, Phase::kSqueeze}}, std::nullopt);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  EXPECT_FALSE(plan->need_arm);
  EXPECT_TRUE(plan->poses.empty());
  EXPECT_TRUE(plan->slide_ends.empty());
  EXPECT_TRUE(plan->warnings.empty());
}

TEST(ExplorerPlan, PlansTheMotionsFromTheLatestJoints) {
  Planning s;
  auto plan = plan_run(s.options, {}, s.q0);  // the configured phases: all four
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  EXPECT_EQ(plan->phases, kAll);
  EXPECT_TRUE(plan->need_arm);
  EXPECT_EQ(plan->q_start, s.q0);
  // The lift raises the flange by lift_height with its rotation kept.
  const estimation::Pose start = estimation::flange_pose(s.q0);
  const estimation::Pose lifted = estimation::flange_pose(plan->q_lift);
  EXPECT_NEAR(
      (lifted.position - start.position - Eigen::Vector3d(0, 0, s.options.lift_height)).norm(), 0.0,
      1e-6);
  // The poses are the planner's from the lifted joints, the start pose first.
  auto poses =
      estimation::plan_rotate_poses(plan->q_lift, s.options.rotation_flange_grasp, s.options.poses);
  ASSERT_TRUE(poses.ok());
  ASSERT_EQ(plan->poses.size(), poses->poses.size());
  for (std::size_t i = 0; i < poses->poses.size(); ++i) {
    EXPECT_EQ(plan->poses[i], poses->poses[i].q) << "pose " << i;
  }
  EXPECT_EQ(plan->warnings, poses->warnings);
  EXPECT_EQ(plan->slide_ends.size(), s.options.slide_speeds.size());
}

// The tilts about the grasp line are sized to the object in the run (rotate_sizing.hpp): the plan
// holds candidates with smaller ones, each with the planner's warnings, which say so; the first
// keeps what the planner said of the configured tilts.
TEST(ExplorerPlan, KeepsThePosePlannersWarnings) {
  Planning s;
  // At the simulator's start pose the joint limits already reduce one tilt.
  auto plan = plan_run(s.options, {std::nullopt, {Phase::kContact, Phase::kRotate}}, s.q0);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  ASSERT_GE(plan->rotate_options.size(), 2u);
  EXPECT_EQ(plan->warnings, plan->rotate_options.front().warnings);
  const auto& smaller = plan->rotate_options[1].warnings;
  ASSERT_FALSE(smaller.empty());
  EXPECT_TRUE(std::any_of(smaller.begin(), smaller.end(), [](const std::string& w) {
    return w.find("reduced from ±40 to ±") != std::string::npos &&
           w.find("by the gravity moment bound") != std::string::npos;
  })) << ::testing::PrintToString(smaller);
  EXPECT_NE(smaller, plan->warnings);
  // Pure: the same inputs give the same plan.
  auto again = plan_run(s.options, {std::nullopt, {Phase::kContact, Phase::kRotate}}, s.q0);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->warnings, plan->warnings);
  EXPECT_EQ(again->poses, plan->poses);
  EXPECT_TRUE(again->slide_ends.empty());
}

TEST(ExplorerRunEstimate, AddsThePlansWarningsAfterTheEstimatesOwn) {
  Planning s;
  const estimation::Trace empty;
  const estimation::Estimate plain = estimate_run(empty, s.options, {});
  const estimation::Estimate e = estimate_run(empty, s.options, {"tilt a", "tilt b"}, "run 3");
  ASSERT_EQ(e.warnings.size(), plain.warnings.size() + 2);
  for (std::size_t i = 0; i < plain.warnings.size(); ++i) {
    EXPECT_EQ(e.warnings[i], plain.warnings[i]);
  }
  EXPECT_EQ(e.warnings[plain.warnings.size()], "pose planner: tilt a");
  EXPECT_EQ(e.warnings[plain.warnings.size() + 1], "pose planner: tilt b");
}

}  // namespace
}  // namespace palpa::daemon::explorer::test
