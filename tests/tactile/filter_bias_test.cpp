// Bias removal and logic filter of protocols.md §2.6.
#include "drivers/tactile/bias_remover.hpp"
#include "drivers/tactile/logic_filter.hpp"

#include <gtest/gtest.h>

namespace {

using namespace palpa::tactile;

Volts constant(double v) {
  return Volts::Constant(v);
}

TEST(TactileBias, DiscardsTenThenAveragesOneHundred) {
  BiasRemover bias;
  Volts out;
  // The first 10 samples are far off (a finger settling) and must not enter the average.
  for (int i = 0; i < 10; ++i) {
    EXPECT_FALSE(bias.process(constant(3.0), out));
  }
  // The next 100 alternate 1.0 and 1.2: the bias is 1.1 exactly in every taxel.
  for (int i = 0; i < 99; ++i) {
    EXPECT_FALSE(bias.process(constant(i % 2 == 0 ? 1.0 : 1.2), out)) << i;
    EXPECT_EQ(bias.samples_left(), 100 - i - 1);
  }
  EXPECT_TRUE(bias.process(constant(1.2), out));
  ASSERT_TRUE(bias.ready());
  EXPECT_NEAR(bias.bias()(0), 1.1, 1e-12);
  EXPECT_NEAR(bias.bias()(24), 1.1, 1e-12);
  EXPECT_NEAR(out(3), 0.1, 1e-12);
  EXPECT_TRUE(bias.process(constant(1.5), out));
  EXPECT_NEAR(out(7), 0.4, 1e-12);
}

TEST(TactileBias, RecomputeKeepsTheOldBiasUntilTheNewOneIsComplete) {
  BiasRemover bias(2, 4);
  Volts out;
  for (int i = 0; i < 6; ++i) {
    (void)bias.process(constant(1.0), out);
  }
  ASSERT_TRUE(bias.ready());
  bias.recompute(3);
  EXPECT_TRUE(bias.collecting());
  EXPECT_EQ(bias.samples_left(), 5);
  // 2 discarded + 3 averaged at 2.0; meanwhile the old bias 1.0 applies.
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(bias.process(constant(2.0), out));
    EXPECT_NEAR(out(0), 1.0, 1e-12);
  }
  ASSERT_TRUE(bias.process(constant(2.0), out));
  EXPECT_FALSE(bias.collecting());
  EXPECT_NEAR(out(0), 0.0, 1e-12);
  EXPECT_NEAR(bias.bias()(0), 2.0, 1e-12);
}

TEST(TactileBias, ResetForgetsTheBias) {
  BiasRemover bias(0, 2);
  Volts out;
  (void)bias.process(constant(1.0), out);
  EXPECT_TRUE(bias.process(constant(1.0), out));
  bias.reset();
  EXPECT_FALSE(bias.ready());
  EXPECT_FALSE(bias.process(constant(1.0), out));
}

TEST(TactileLogicFilter, RejectsJumpsAboveTheThreshold) {
  LogicFilter filter(0.05, 5);
  EXPECT_EQ(filter.process(constant(1.0)), FilterVerdict::kAccepted);
  Volts small = constant(1.0);
  small(3) = 1.04;  // below 0.05
  EXPECT_EQ(filter.process(small), FilterVerdict::kAccepted);
  Volts spike = small;
  spike(20) = 1.2;  // one taxel jumps 0.2 V
  EXPECT_EQ(filter.process(spike), FilterVerdict::kRejected);
  // The reference is still the last accepted sample.
  EXPECT_EQ(filter.process(small), FilterVerdict::kAccepted);
  EXPECT_EQ(filter.rejected(), 1U);
}

TEST(TactileLogicFilter, AcceptsAfterFiveRejectionsAndSaysSo) {
  LogicFilter filter(0.05, 5);
  ASSERT_EQ(filter.process(constant(1.0)), FilterVerdict::kAccepted);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(filter.process(constant(2.0)), FilterVerdict::kRejected) << i;
  }
  EXPECT_EQ(filter.consecutive_rejections(), 5);
  EXPECT_EQ(filter.process(constant(2.0)), FilterVerdict::kForced);
  EXPECT_EQ(filter.forced(), 1U);
  // The forced sample is the new reference.
  EXPECT_EQ(filter.process(constant(2.01)), FilterVerdict::kAccepted);
  EXPECT_EQ(filter.consecutive_rejections(), 0);
}

}  // namespace
