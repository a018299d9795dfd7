// Rotate sized to the object in hand (daemon/explorer/rotate_sizing.hpp, issue 17 item 4): the
// level hold's mass and lever choose the tilt set and the grip so that the gravity moment about
// the grasp line stays under explorer.torsion_margin of the pads' torsional friction; and whole
// runs in the in-process world of the catalog objects that slipped (ycb_006_mustard_bottle) and
// timed out a squeeze step (ycb_061_foam_brick) with the fixed 8 N grip and the fixed step time.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "daemon/explorer/plan.hpp"
#include "daemon/explorer/rotate_sizing.hpp"
#include "estimation/frames.hpp"
#include "sim_harness.hpp"

namespace palpa::daemon::explorer::test {
namespace {

constexpr double kG = 9.81;
constexpr double kDeg = std::numbers::pi / 180.0;

// The level pose: gravity along grasp −y (physics.md §3.1).
const Eigen::Vector3d kG0(0.0, -kG, 0.0);

// Gravity in the grasp frame after a tilt about grasp axis `axis`.
Eigen::Vector3d tilted(const Eigen::Vector3d& axis, double tilt) {
  return Eigen::AngleAxisd(tilt, axis).toRotationMatrix().transpose() * kG0;
}

// A candidate: level, then ±tilt about grasp x and ±z_tilt about the grasp line.
RotateOption option(double z_tilt) {
  RotateOption o;
  o.gravity = {kG0, tilted(Eigen::Vector3d::UnitX(), 40 * kDeg),
               tilted(Eigen::Vector3d::UnitX(), -40 * kDeg)};
  if (z_tilt > 0.0) {
    o.gravity.push_back(tilted(Eigen::Vector3d::UnitZ(), z_tilt));
    o.gravity.push_back(tilted(Eigen::Vector3d::UnitZ(), -z_tilt));
  }
  o.poses.assign(o.gravity.size(), JointVector::Zero());
  o.grasp_line_tilt = z_tilt;
  return o;
}

// The pair wrench of a held object of mass m with its COM at r (grasp frame), pose gravity g.
estimation::Wrench held(double m, const Eigen::Vector3d& r, const Eigen::Vector3d& g) {
  estimation::Wrench w;
  w.head<3>() = m * g;
  w.tail<3>() = r.cross(m * g);
  return w;
}

ExplorerOptions sizing_options() {
  ExplorerOptions o;
  o.rotate_grip_force = 8.0;
  o.rotate_grip_max = 14.0;
  o.torsion_margin = 0.6;
  o.torsion_coefficient = 0.004;
  o.com_hang_bound = 0.025;
  return o;
}

const std::vector<RotateOption> kCandidates{option(40 * kDeg), option(25 * kDeg), option(0.0)};

TEST(RotateSizing, AHeavyObjectGetsTheLargestTiltItsGripCanHold) {
  const ExplorerOptions o = sizing_options();
  // The mustard bottle: 0.603 kg, no lever across gravity. At ±40° about the grasp line its
  // moment may reach m·g·0.025·sin 40° = 0.095 N·m: 19.8 N of grip at 0.6 of 2·0.004 m·grip,
  // above 14 N; at ±25°, 0.0625 N·m: 13.0 N.
  const RotateSizing s =
      size_rotate(held(0.603, Eigen::Vector3d::Zero(), kG0), kG0, kCandidates, o);
  ASSERT_TRUE(s.ok);
  EXPECT_NEAR(s.mass, 0.603, 1e-9);
  EXPECT_EQ(s.option, 1u);
  const double moment = 0.603 * kG * 0.025 * std::sin(25 * kDeg);
  EXPECT_NEAR(s.moment, moment, 1e-9);
  EXPECT_NEAR(s.grip, moment / (0.6 * 2.0 * 0.004), 1e-9);
  EXPECT_LE(s.grip, o.rotate_grip_max);
  EXPECT_GT(s.grip, o.rotate_grip_force);
}

TEST(RotateSizing, ALightObjectKeepsTheTiltsAndTheLeastGrip) {
  const ExplorerOptions o = sizing_options();
  const RotateSizing s =
      size_rotate(held(0.058, Eigen::Vector3d::Zero(), kG0), kG0, kCandidates, o);
  ASSERT_TRUE(s.ok);
  EXPECT_EQ(s.option, 0u);
  EXPECT_DOUBLE_EQ(s.grip, o.rotate_grip_force);
}

TEST(RotateSizing, TheLeverAcrossGravityIsMeasuredAndCounts) {
  const ExplorerOptions o = sizing_options();
  // box_1's COM 10 mm along grasp x: a level moment about the grasp line the hold sees.
  const Eigen::Vector3d r(0.010, 0.0, -0.002);
  const RotateSizing s = size_rotate(held(0.215, r, kG0), kG0, kCandidates, o);
  ASSERT_TRUE(s.ok);
  EXPECT_NEAR(s.lever.x(), 0.010, 1e-9);
  EXPECT_NEAR(s.lever.z(), -0.002, 1e-9);
  double worst = 0.0;
  for (const auto& g : kCandidates[s.option].gravity) {
    worst = std::max(worst, worst_grasp_moment(0.215, 0.215 * r, kG0, o.com_hang_bound, g));
  }
  EXPECT_NEAR(s.moment, worst, 1e-9);
  // The lever's own moment at level alone: m·g·r_x.
  EXPECT_GE(s.moment, 0.215 * kG * 0.010 - 1e-12);
}

TEST(RotateSizing, AMomentNoGripCanHoldIsRefused) {
  const ExplorerOptions o = sizing_options();
  // 0.6 kg with its COM 3 cm along x: 0.18 N·m level, above 0.6 · 2 · 0.004 · 14 = 0.067 N·m.
  const RotateSizing s =
      size_rotate(held(0.6, Eigen::Vector3d(0.03, 0.0, 0.0), kG0), kG0, kCandidates, o);
  EXPECT_FALSE(s.ok);
}

TEST(RotateSizing, GripCrosstalkDoesNotHideTheWeight) {
  const ExplorerOptions o = sizing_options();
  // A foam brick's 0.27 N of weight next to 0.5 N of the grip's crosstalk along +y: the
  // projection on gravity is negative, |F| is not.
  estimation::Wrench w = held(0.028, Eigen::Vector3d::Zero(), kG0);
  w(1) += 0.5;
  const RotateSizing s = size_rotate(w, kG0, kCandidates, o);
  ASSERT_TRUE(s.ok);
  EXPECT_GT(s.mass, 0.028 * 0.5);
}

TEST(RotateSizing, PlanRunOffersSmallerTiltsAboutTheGraspLine) {
  auto wc = world_config_for("ycb_006_mustard_bottle");
  const ExplorerOptions o = options_for(wc);
  auto plan = plan_run(o, {}, wc.q0);
  ASSERT_TRUE(plan) << plan.error().message;
  ASSERT_GE(plan->rotate_options.size(), 3u);
  for (std::size_t k = 1; k < plan->rotate_options.size(); ++k) {
    EXPECT_LT(plan->rotate_options[k].grasp_line_tilt, plan->rotate_options[k - 1].grasp_line_tilt);
    EXPECT_EQ(plan->rotate_options[k].poses.size(), plan->rotate_options[k].gravity.size());
  }
  EXPECT_EQ(plan->rotate_options.back().grasp_line_tilt, 0.0);
  EXPECT_EQ(plan->poses, plan->rotate_options.front().poses);
}

TEST(RotateSizing, PlanRunRefusesAMarginAtTheSlipThreshold) {
  auto wc = world_config_for("denkmit_m");
  ExplorerOptions o = options_for(wc);
  o.torsion_margin = o.slip_fraction;
  auto plan = plan_run(o, {}, wc.q0);
  ASSERT_FALSE(plan);
  EXPECT_NE(plan.error().message.find("torsion_margin"), std::string::npos);
  o = options_for(wc);
  o.rotate_grip_max = o.rotate_grip_force - 1.0;
  plan = plan_run(o, {}, wc.q0);
  ASSERT_FALSE(plan);
  EXPECT_NE(plan.error().message.find("rotate_grip_max"), std::string::npos);
}

// A whole run of `object` in the in-process world; its reason when it did not complete.
std::string run(const std::string& object, Harness*& out) {
  static std::unique_ptr<Harness> h;
  auto wc = world_config_for(object, 3);
  h = std::make_unique<Harness>(wc, options_for(wc));
  out = h.get();
  h->cycle();
  if (auto ok = h->explorer.start({object, {}}); !ok) {
    return ok.error().message;
  }
  if (!h->run_until_done(400.0)) {
    return "the run did not end";
  }
  const auto& events = h->explorer.trace().events;
  if (h->sink.status == RunStatus::kCompleted) {
    return "";
  }
  return events.back().reason ? *events.back().reason : "aborted";
}

TEST(RotateSizing, TheMustardBottleIsCarriedWithoutSlip) {
  Harness* h = nullptr;
  EXPECT_EQ(run("ycb_006_mustard_bottle", h), "");
  // The grip was raised above the level hold's for the tilts, within the limits.
  EXPECT_GT(h->max_grip, h->explorer.options().rotate_grip_force + 1.0);
  EXPECT_LE(h->max_grip, h->explorer.options().limits.max_grip_force);
}

TEST(RotateSizing, TheFoamBrickCompletesItsSqueezeSteps) {
  Harness* h = nullptr;
  EXPECT_EQ(run("ycb_061_foam_brick", h), "");
}

}  // namespace
}  // namespace palpa::daemon::explorer::test
