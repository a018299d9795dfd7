// The realistic world's effects outside physics.md's model (tools/sim/world/realism.hpp,
// pad_creep.hpp; docs/sim.md "The realistic world"): each one is there when the catalog's realism
// block is on, of the size its figure says, and absent when it is off; the block's parse errors
// name the key and its line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <string>

#include "tests/sim/world_helpers.hpp"
#include "tools/sim/world/trace_recorder.hpp"

namespace palpa::sim {
namespace {

using namespace palpa::sim::testing;
using ::testing::HasSubstr;

constexpr double kDeg = std::numbers::pi / 180.0;

double angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

TEST(SimRealism, ShippedCatalogSwitchesItOnAndOffLeavesTheModel) {
  const WorldConfig on = config_for("denkmit_m", 4);
  ASSERT_TRUE(on.realism.enabled);
  World model(model_config_for("denkmit_m", 4));
  EXPECT_EQ(angle_between(model.grasp_rotation(), model.measured_grasp_rotation()), 0.0);
  grasp_with(model, 8.0);
  EXPECT_EQ(model.grip_force(), model.gripper().force());
  // The model world's true tangential force while resting is zero (no support shear).
  EXPECT_LT(model.true_wrench(1).head<2>().norm(), 1e-12);
}

TEST(SimRealism, TheToolAndTheJointsAreWhereTheRobotDoesNotThinkThey) {
  World w(config_for("denkmit_m", 4));
  const double joints = 7.0 * w.config().realism.joint_offset_deg;  // at most
  const double angle = angle_between(w.grasp_rotation(), w.measured_grasp_rotation()) / kDeg;
  EXPECT_GT(angle, w.config().realism.tool_misalignment_deg - joints);
  EXPECT_LT(angle, w.config().realism.tool_misalignment_deg + joints);
  const auto& offset = w.realism_draws().joint_offset;
  EXPECT_GT(offset.norm(), 0.0);
  EXPECT_LE(offset.cwiseAbs().maxCoeff(), w.config().realism.joint_offset_deg * kDeg);
}

TEST(SimRealism, TheSupportShearsTheFingersWhileTheObjectRests) {
  World w(config_for("denkmit_m", 4));
  grasp_with(w, 8.0);
  ASSERT_EQ(w.object_state(), ObjectState::kOnSupport);
  const double share = w.realism_draws().support_shear;
  EXPECT_GT(share, 0.0);
  // Finger 1's sensor axes are the grasp axes: its shear is the support's, share·grip.
  EXPECT_NEAR(w.true_wrench(1).head<2>().norm(), share * w.grip_force(), 1e-9);
  // Lifted, the support has no hold on it any more: the shear is the weight's alone.
  lift(w, 0.06);
  ASSERT_EQ(w.object_state(), ObjectState::kCarried);
  const Eigen::Vector3d g = w.gravity_in_grasp();
  EXPECT_NEAR(w.true_wrench(1)(0) + -w.true_wrench(2)(0), w.config().object.mass * g.x(), 1e-6);
}

TEST(SimRealism, TheGripCreepsAtConstantWidthAndLoadsAboveItsUnloading) {
  World w(config_for("denkmit_m", 4));
  const RealismSpec& r = w.config().realism;
  const double contact = w.contact().contact_width();
  w.gripper().set_force_limit(20.0);
  w.gripper().move(contact - 0.002, 0.005);
  run_for(w, 2.5);
  ASSERT_FALSE(w.gripper().moving());
  const double start = w.grip_force();
  run_for(w, 3.0 * r.pad_creep_time);
  const double elastic = w.gripper().force();
  // The elastic model's force is constant at constant width; the contact's relaxes towards
  // (1 − creep) of it, most of the way after three time constants.
  EXPECT_LT(w.grip_force(), start);
  EXPECT_NEAR(w.grip_force(), elastic * (1.0 + r.pad_hysteresis - r.pad_creep),
              0.1 * r.pad_creep * elastic);
  // Opening by 0.2 mm and closing back: the same width carries less on the way out.
  w.gripper().move(contact - 0.0018, 0.005);
  run_for(w, 0.5);
  const double unloading = w.grip_force() / w.gripper().force();
  w.gripper().move(contact - 0.002, 0.005);
  run_for(w, 0.5);
  const double loading = w.grip_force() / w.gripper().force();
  EXPECT_LT(unloading, 1.0 - 0.9 * r.pad_hysteresis);
  EXPECT_GT(loading, 1.0 + 0.9 * r.pad_hysteresis - r.pad_creep);
}

TEST(SimRealism, MomentOffsetsDriftOnTheirOwn) {
  World w(config_for("denkmit_m", 4));
  const Means early = average(w, 1.0);
  run_for(w, 600.0);  // ten minutes in free air
  const Means late = average(w, 1.0);
  // ~1e-4 N·m/√min over 10 min: a few 1e-4 N·m per axis, beside 0.5 mN·m of noise / √500.
  const Eigen::Vector3d walk = (late.f1 - early.f1).tail<3>();
  EXPECT_GT(walk.norm(), 3e-5);
  EXPECT_LT(walk.norm(), 3e-3);
}

TEST(SimRealism, ACarriedObjectCreepsDownThePadsNearTheGripsCapacity) {
  World w(config_for("ycb_006_mustard_bottle", 4));
  const RealismSpec& r = w.config().realism;
  const double weight = w.config().object.mass * 9.81;
  const double mu_s = w.config().object.friction.mu_s;
  // Grip for a load ratio of 0.9: half way between the slip onset (0.8) and the capacity.
  grasp_with(w, weight / (0.9 * 2.0 * mu_s));
  lift(w, 0.06);
  ASSERT_EQ(w.object_state(), ObjectState::kCarried);
  const Eigen::Vector3d before = w.slip_offset();
  run_for(w, 2.0);
  const Eigen::Vector3d crept = w.slip_offset() - before;
  const double x = (0.9 - r.slip_onset) / (1.0 - r.slip_onset);
  EXPECT_NEAR(crept.norm(), r.slip_rate * x * x * 2.0, 0.3 * r.slip_rate * x * x * 2.0);
  EXPECT_LT(crept.y(), 0.0);  // along gravity (−y of the grasp frame at the start pose)
  // A firm grip does not creep.
  World firm(config_for("ycb_006_mustard_bottle", 4));
  grasp_with(firm, weight / (0.5 * 2.0 * mu_s));
  lift(firm, 0.06);
  run_for(firm, 2.0);
  EXPECT_EQ(firm.slip_offset().norm(), 0.0);
}

TEST(SimRealism, RecordedReadingsAreQuantisedAndPosesMeasured) {
  World w(config_for("denkmit_m", 4));
  auto trace = record_exploration(w);
  ASSERT_TRUE(trace.ok()) << trace.error().message;
  const RealismSpec& r = w.config().realism;
  int rotate = 0;
  for (const auto& s : trace->samples) {
    for (int i = 0; i < 6; ++i) {
      const double q = i < 3 ? r.quantisation_force : r.quantisation_moment;
      ASSERT_NEAR(s.f1(i) / q, std::round(s.f1(i) / q), 1e-6) << "t " << s.t << " axis " << i;
    }
    if (s.rotation && s.q) {
      // The trace's R is the robot's: its measured joints through the nominal tool.
      const auto flange = estimation::flange_pose(*s.q);
      ASSERT_LT(angle_between(*s.rotation, flange.rotation * w.config().rotation_flange_grasp),
                1e-9);
      ++rotate;
    }
  }
  EXPECT_GT(rotate, 100);
}

TEST(SimRealism, BadFiguresNameTheKeyAndTheLine) {
  auto text = [](const std::string& realism) {
    return std::string(
               "version: 1\n"
               "pad: {model: power, k: 5.3e6, n: 2.0, shear_stiffness: 2500.0}\n"
               "sensor: {noise_force: 0.03, noise_moment: 0.0005, bias_force: 0.3, "
               "bias_moment: 0.003, crosstalk: 0.03, drift_force: 0.01, rate: 500}\n") +
           (realism.empty() ? std::string() : "realism:\n" + realism) +
           "objects:\n"
           "  - {name: cube, mass: 0.2, com: [0, 0, 0], width: 0.05, stiffness: {model: rigid},\n"
           "     friction: {mu_s: 0.8, mu_k: 0.6, sigma: 0.4}}\n";
  };
  auto error = [&](const std::string& realism) {
    auto c = parse_catalog(text(realism), "t.yaml");
    EXPECT_FALSE(c.ok());
    return c.ok() ? std::string() : c.error().message;
  };
  EXPECT_THAT(error("  enabled: true\n  pad_creep: 0.9\n"),
              HasSubstr("t.yaml: realism.pad_creep (line 6): must be in [0, 0.5], got 0.9"));
  EXPECT_THAT(error("  enabled: yes please\n"),
              HasSubstr("realism.enabled (line 5): must be true or false"));
  EXPECT_THAT(error("  pad_creep: 0.1\n"), HasSubstr("realism.enabled: missing"));
  EXPECT_THAT(error("  enabled: true\n  pad_crepe: 0.1\n"),
              HasSubstr("realism.pad_crepe: unknown key"));
  EXPECT_THAT(error("  enabled: true\n  slip_rate: .nan\n"),
              HasSubstr("realism.slip_rate (line 6): must be finite"));
  auto ok = parse_catalog(text("  enabled: false\n  support_shear: 0.01\n"), "t.yaml");
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_FALSE(ok->realism.enabled);
  EXPECT_EQ(ok->realism.support_shear, 0.01);
  // Without the block the world is the model.
  auto none = parse_catalog(text(""), "t.yaml");
  ASSERT_TRUE(none.ok()) << none.error().message;
  EXPECT_FALSE(none->realism.enabled);
}

}  // namespace
}  // namespace palpa::sim
