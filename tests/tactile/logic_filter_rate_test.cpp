// The logic filter's threshold for a link slower than TSR's 500 Hz (logic_filter.hpp, §2.6): the
// same volts per second. Through the WSG 50's script (~50 Hz, §2.8) a move TSR's filter passes at
// 500 Hz passes frame by frame; a spike is still rejected.
#include <gtest/gtest.h>

#include "drivers/tactile/logic_filter.hpp"

namespace palpa::tactile {
namespace {

TEST(LogicFilterRate, TheThresholdKeepsTsrsVoltsPerSecond) {
  EXPECT_DOUBLE_EQ(LogicFilter::threshold_for_rate(500.0), LogicFilter::kDefaultThreshold);
  EXPECT_DOUBLE_EQ(LogicFilter::threshold_for_rate(50.0), 10 * LogicFilter::kDefaultThreshold);
  // Faster links, and no rate at all, keep TSR's own.
  EXPECT_DOUBLE_EQ(LogicFilter::threshold_for_rate(1000.0), LogicFilter::kDefaultThreshold);
  EXPECT_DOUBLE_EQ(LogicFilter::threshold_for_rate(0.0), LogicFilter::kDefaultThreshold);
}

// A taxel moving 20 V/s (0.04 V per 2 ms: within TSR's 0.05 V at 500 Hz) seen at 50 Hz: 0.4 V per
// frame.
TEST(LogicFilterRate, AMoveAtTheScriptsRatePassesWhereTheDefaultRejectsItFiveTimesRunning) {
  LogicFilter script(LogicFilter::threshold_for_rate(50.0));
  LogicFilter tsr;
  Volts v = Volts::Constant(1.0);
  ASSERT_EQ(script.process(v), FilterVerdict::kAccepted);
  ASSERT_EQ(tsr.process(v), FilterVerdict::kAccepted);
  int tsr_rejected = 0;
  for (int k = 0; k < 5; ++k) {
    v(3) += 0.4;
    EXPECT_EQ(script.process(v), FilterVerdict::kAccepted) << k;
    tsr_rejected += tsr.process(v) == FilterVerdict::kRejected ? 1 : 0;
  }
  EXPECT_EQ(tsr_rejected, 5);
  // A 1 V spike in one frame is a glitch at the script's rate too.
  Volts spike = v;
  spike(7) += 1.0;
  EXPECT_EQ(script.process(spike), FilterVerdict::kRejected);
  EXPECT_EQ(script.process(v), FilterVerdict::kAccepted);
}

}  // namespace
}  // namespace palpa::tactile
