// Command guard: finite, inside the iiwa 7 R800 limits, within one step of the last safe command;
// a rejection stops and holds, never clips.
#include "drivers/fri/command_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace palpa::fri {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

GuardConfig config(double step_time = 0.001) {
  GuardConfig c;
  c.max_joint_speed = GuardConfig::filled(0.5);  // rad/s → 0.5 mrad per 1 ms step
  c.step_time = step_time;
  return c;
}

TEST(FriCommandGuard, AcceptsSmallStepsAndHoldsWithoutProposal) {
  CommandGuard guard(config());
  const JointArray start{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7};
  guard.track(start, GuardSource::kMeasured);
  JointArray next = start;
  next[0] += 0.0004;
  EXPECT_EQ(guard.apply(next), next);
  EXPECT_EQ(guard.apply(std::nullopt), next);  // nothing new: hold the last safe command
  EXPECT_EQ(guard.held_cycles(), 1U);
  EXPECT_FALSE(guard.stopped());
}

TEST(FriCommandGuard, StepLimitScalesWithStepTime) {
  CommandGuard guard(config(0.010));
  guard.track(JointArray{}, GuardSource::kMeasured);
  JointArray next{};
  next[3] = 0.004;  // 4 mrad: too much in 1 ms, fine in 10 ms
  EXPECT_EQ(guard.apply(next), next);
  CommandGuard strict(config());
  strict.track(JointArray{}, GuardSource::kMeasured);
  EXPECT_EQ(strict.apply(next), JointArray{});
  EXPECT_EQ(strict.stop_reason(), GuardStop::kStepTooLarge);
  EXPECT_EQ(strict.stop_joint(), 3U);
}

TEST(FriCommandGuard, NonFiniteStopsAndHolds) {
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    CommandGuard guard(config());
    const JointArray start{0, 0, 0, 0, 0, 0, 0};
    guard.track(start, GuardSource::kMeasured);
    JointArray next = start;
    next[5] = bad;
    EXPECT_EQ(guard.apply(next), start);
    EXPECT_EQ(guard.stop_reason(), GuardStop::kNotFinite);
    EXPECT_EQ(guard.stop_joint(), 5U);
  }
}

TEST(FriCommandGuard, JointLimitsOfTheIiwa7) {
  const JointArray limits = GuardConfig::iiwa7_limits();
  const double expected[] = {170, 120, 170, 120, 170, 120, 175};
  for (std::size_t i = 0; i < kJointCount; ++i) {
    EXPECT_DOUBLE_EQ(limits[i], expected[i] * kDeg);
  }

  GuardConfig c = config();
  c.max_joint_speed = GuardConfig::filled(100.0);  // only the limits matter here
  CommandGuard guard(c);
  JointArray near{};
  near[6] = 174.9 * kDeg;
  guard.track(near, GuardSource::kMeasured);
  EXPECT_EQ(guard.apply(near), near);
  JointArray beyond = near;
  beyond[6] = 175.1 * kDeg;  // not clipped to 175: rejected
  EXPECT_EQ(guard.apply(beyond), near);
  EXPECT_EQ(guard.stop_reason(), GuardStop::kOutsideLimits);
  EXPECT_EQ(guard.stop_joint(), 6U);
  JointArray negative{};
  negative[1] = -120.1 * kDeg;
  CommandGuard other(c);
  other.track(JointArray{}, GuardSource::kMeasured);
  EXPECT_EQ(other.apply(negative), JointArray{});
  EXPECT_EQ(other.stop_reason(), GuardStop::kOutsideLimits);
}

TEST(FriCommandGuard, StoppedIgnoresCommandsUntilCleared) {
  CommandGuard guard(config());
  guard.track(JointArray{}, GuardSource::kMeasured);
  JointArray jump{};
  jump[0] = 0.1;
  EXPECT_EQ(guard.apply(jump), JointArray{});
  ASSERT_TRUE(guard.stopped());
  JointArray fine{};
  fine[0] = 0.0001;
  EXPECT_EQ(guard.apply(fine), JointArray{});  // still stopped: held
  EXPECT_EQ(guard.stop_reason(), GuardStop::kStepTooLarge);
  guard.clear_stop();
  EXPECT_EQ(guard.apply(fine), fine);
}

TEST(FriCommandGuard, RejectsUnusableConfiguration) {
  GuardConfig c = config();
  c.max_joint_speed[3] = 0.0;
  EXPECT_THROW(CommandGuard{c}, std::invalid_argument);
  c = config();
  c.lower_limit[2] = c.upper_limit[2];
  EXPECT_THROW(CommandGuard{c}, std::invalid_argument);
  c = config();
  c.upper_limit[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(CommandGuard{c}, std::invalid_argument);
  c = config(0.0);
  EXPECT_THROW(CommandGuard{c}, std::invalid_argument);
}

TEST(FriCommandGuard, UnsafeTrackedPositionsAreNeverTaken) {
  CommandGuard guard(config());
  const JointArray start{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7};
  EXPECT_TRUE(guard.track(start, GuardSource::kMeasured));
  JointArray bad = start;
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(guard.track(bad, GuardSource::kIpo));
  EXPECT_EQ(guard.last_safe(), start);
  EXPECT_EQ(guard.stop_detail().source, GuardSource::kIpo);
  EXPECT_EQ(describe(guard.stop_detail()), "A3 interpolator position not finite (nan)");
  guard.clear_stop();
  bad[2] = 3.5;  // beyond 170°
  EXPECT_FALSE(guard.track(bad, GuardSource::kMeasured));
  EXPECT_EQ(guard.last_safe(), start);
  EXPECT_EQ(guard.stop_reason(), GuardStop::kOutsideLimits);
  EXPECT_EQ(describe(guard.stop_detail()),
            "A3 measured position 3.5 rad above the limit 2.967 rad");
}

TEST(FriCommandGuard, TheStepIsPerJointAndTheFirstReasonIsKept) {
  GuardConfig c = config(0.005);
  c.max_joint_speed[3] = 0.1;  // A4: 0.5 mrad per 5 ms step
  CommandGuard guard(c);
  guard.track(JointArray{}, GuardSource::kMeasured);
  JointArray next{};
  next[0] = 0.002;  // fine for A1 (2.5 mrad)
  EXPECT_EQ(guard.apply(next), next);
  next[3] = 0.031;
  EXPECT_NE(guard.apply(next), next);
  EXPECT_EQ(describe(guard.stop_detail()), "A4 step 0.031 rad above the limit 0.0005 rad");
  guard.protocol_fault(GuardSource::kSendPeriod, 1000, 5);
  EXPECT_EQ(guard.stop_reason(), GuardStop::kStepTooLarge);
}

TEST(FriCommandGuard, MonitorOnlyNeverTakesAProposal) {
  GuardConfig c = config();
  c.monitor_only = true;
  CommandGuard guard(c);
  guard.track(JointArray{}, GuardSource::kMeasured);
  JointArray next{};
  next[0] = 0.0001;
  EXPECT_EQ(guard.apply(next), JointArray{});
  EXPECT_FALSE(guard.stopped());
}

}  // namespace
}  // namespace palpa::fri
