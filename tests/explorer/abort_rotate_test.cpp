// Aborts in the rotate phase: a finger silent or faulted, the gripper gone, commanding lost,
// rotational slip, a request (with the gripper opening as configured).
#include "abort_support.hpp"

namespace palpa::daemon::explorer::test {
namespace {

using estimation::EventKind;

TEST(ExplorerAbort, FingerGoingSilentMidRotate) {
  Fixture f;
  ASSERT_TRUE(f.h.explorer.start({}).ok());
  ASSERT_TRUE(until_rotating(f.h));
  // Finger 2's stream stops: its latest sample gets older every cycle.
  const double since = f.h.world.time();
  const double last_age = f.h.last_input.fingers[1].age;
  f.h.tamper = [&](CycleInput& in) { in.fingers[1].age = last_age + (f.h.world.time() - since); };
  cycle_until_stopped(f.h);
  // It took the configured age, not more than one cycle beyond it.
  EXPECT_LE(f.h.last_input.fingers[1].age, f.options.limits.max_finger_age + f.h.period + 1e-9);
  EXPECT_GT(f.h.last_input.fingers[1].age, f.options.limits.max_finger_age);
  expect_safe_abort(f.h, "finger 2", Phase::kRotate);
}

TEST(ExplorerAbort, FingerFaultedMidRotate) {
  Fixture f;
  ASSERT_TRUE(f.h.explorer.start({}).ok());
  ASSERT_TRUE(until_rotating(f.h));
  f.h.tamper = [](CycleInput& in) { in.fingers[0].ok = false; };
  f.h.cycle();
  expect_safe_abort(f.h, "finger 1", Phase::kRotate);
}

TEST(ExplorerAbort, GripperDisconnected) {
  Fixture f;
  ASSERT_TRUE(f.h.explorer.start({}).ok());
  ASSERT_TRUE(until_rotating(f.h));
  f.h.tamper = [](CycleInput& in) { in.gripper.connected = false; };
  f.h.cycle();
  expect_safe_abort(f.h, "gripper disconnected", Phase::kRotate);
}

TEST(ExplorerAbort, CommandingLostMidMotion) {
  Fixture f;
  ASSERT_TRUE(f.h.explorer.start({}).ok());
  ASSERT_TRUE(until_rotating(f.h));
  f.h.tamper = [](CycleInput& in) { in.commanding = false; };
  f.h.cycle();
  expect_safe_abort(f.h, "commanding lost", Phase::kRotate);
}

TEST(ExplorerAbort, RotationalSlip) {
  Fixture f;
  ASSERT_TRUE(f.h.explorer.start({}).ok());
  ASSERT_TRUE(until_rotating(f.h));
  // The sensed moment about the grasp line rises to the pads' torsional capacity (both fingers),
  // at the grip the level hold chose (at least rotate_grip_force, rotate_sizing.hpp).
  const double grip = std::max(f.options.rotate_grip_force, f.h.world.gripper().force());
  const double capacity = 2.0 * f.options.torsion_coefficient * grip;
  f.h.tamper = [&](CycleInput& in) {
    in.fingers[0].wrench(5) = 0.6 * capacity;
    in.fingers[1].wrench(5) = -0.6 * capacity;
  };
  cycle_until_stopped(f.h, 0.2);
  expect_safe_abort(f.h, "rotational slip", Phase::kRotate);
}

TEST(ExplorerAbort, RequestMidRotateOpensWhenConfigured) {
  const auto wc = quick_world("denkmit_er");
  ExplorerOptions o = quick_options(wc);
  o.on_abort = AbortAction::kOpen;
  Fixture f("denkmit_er", &o);
  ASSERT_TRUE(f.h.explorer.start({}).ok());
  ASSERT_TRUE(until_rotating(f.h));
  f.h.explorer.abort("requested over the socket");
  EXPECT_TRUE(f.h.explorer.running());  // takes effect on the next cycle
  f.h.cycle();
  EXPECT_EQ(f.h.port.last().kind, GripperCommandKind::kRelease);
  const double width = f.h.world.gripper().width();
  expect_safe_abort(f.h, "requested over the socket", Phase::kRotate);
  EXPECT_GT(f.h.world.gripper().width(), width);  // opening
}

}  // namespace
}  // namespace palpa::daemon::explorer::test
