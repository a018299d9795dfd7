// The world behind the emulators' interfaces: the WSG 50 finger model and the driver that brings
// the world to the present, with a manual clock.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/sim/world_helpers.hpp"
#include "tools/sim/world/world_driver.hpp"
#include "tools/sim/world/wsg_finger_adapter.hpp"

namespace palpa::sim {
namespace {

using namespace palpa::sim::testing;

struct Rig {
  World world{config_for("denkmit_m", 5)};
  double now = 0.0;
  WorldDriver driver{world, [this] { return now; }};
  WorldFingerModel fingers{driver};

  void run_until(double t) {
    while (now < t) {
      now += 0.002;
      fingers.advance(0.002);
    }
  }
};

TEST(SimAdapter, GraspThroughTheWsgFingerModelHoldsAtTheForceLimit) {
  Rig r;
  EXPECT_EQ(r.fingers.outcome(), MotionOutcome::kIdle);
  EXPECT_DOUBLE_EQ(r.fingers.stroke(), 0.110);
  MotionGoal goal{MotionKind::kGrasp, 0.062, 0.02, 0.5, 7.0};
  r.fingers.start(goal);
  EXPECT_EQ(r.fingers.outcome(), MotionOutcome::kRunning);
  r.run_until(2.0);
  EXPECT_NEAR(r.world.time(), 2.0, 1e-9);  // the world follows the driver's clock
  EXPECT_EQ(r.fingers.outcome(), MotionOutcome::kGripped);
  const FingerReading reading = r.fingers.reading();
  EXPECT_NEAR(reading.force, 7.0, 0.3);
  EXPECT_NEAR(reading.width, r.world.contact().width_at_force(7.0), 1e-5);
  // halt() keeps a grip.
  r.fingers.halt();
  r.run_until(2.5);
  EXPECT_EQ(r.fingers.outcome(), MotionOutcome::kGripped);
  EXPECT_NEAR(r.world.gripper().force(), 7.0, 1e-3);
  // Release: open again, the motion reaches its width.
  r.fingers.start({MotionKind::kRelease, 0.075, 0.05, 0.5, 7.0});
  r.run_until(4.0);
  EXPECT_EQ(r.fingers.outcome(), MotionOutcome::kReached);
  EXPECT_NEAR(r.fingers.reading().width, 0.075, 1e-5);
  EXPECT_EQ(r.world.gripper().force(), 0.0);
}

TEST(SimAdapter, MovesBlockAndGraspsMissAsTheWsgReportsThem) {
  Rig r;
  r.fingers.start({MotionKind::kPosition, 0.010, 0.05, 0.5, 5.0});
  r.run_until(2.0);
  EXPECT_EQ(r.fingers.outcome(), MotionOutcome::kBlocked);
  EXPECT_NEAR(r.world.gripper().force(), 5.0, 1e-6);
  r.fingers.start({MotionKind::kRelease, 0.100, 0.1, 0.5, 5.0});
  r.run_until(3.0);
  // A grasp whose nominal width is far below the part's: it still meets the part first.
  r.fingers.start({MotionKind::kGrasp, 0.030, 0.05, 0.5, 5.0});
  r.run_until(5.0);
  EXPECT_EQ(r.fingers.outcome(), MotionOutcome::kGripped);
}

TEST(SimAdapter, DriverInterpolatesExternalJoints) {
  World w(config_for("denkmit_m", 5));
  double now = 0.0;
  estimation::JointVector q = w.arm().position();
  WorldDriver driver(w, [&] { return now; });
  driver.set_joint_source([&] { return q; });
  driver.sync_to(0.01);
  const estimation::JointVector start = w.arm().position();
  // One coarse sync of 20 ms with joint 1 moved by 0.02 rad: the world sees 1 rad/s throughout.
  q(0) += 0.02;
  driver.sync_to(0.03);
  EXPECT_NEAR(w.arm().position()(0), start(0) + 0.02, 1e-12);
  EXPECT_NEAR(w.arm().velocity()(0), 1.0, 1e-9);
  EXPECT_NEAR(w.time(), 0.03, 1e-12);
}

}  // namespace
}  // namespace palpa::sim
