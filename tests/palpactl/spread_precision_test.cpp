// palpactl's numbers at the precision their spread justifies (tools/palpactl/spread_precision.hpp).
#include "tools/palpactl/spread_precision.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace palpactl {
namespace {

TEST(SpreadPrecision, TheSpreadHasTwoSignificantDigitsAndTheValueItsLastPlace) {
  EXPECT_EQ(with_spread(3414.6, 7.3318), "3414.6 ± 7.3");  // the example
  EXPECT_EQ(with_spread(0.31234, 0.000234), "0.31234 ± 0.00023");
  EXPECT_EQ(with_spread(0.5, 0.012), "0.500 ± 0.012");  // trailing zeros are precision too
  EXPECT_EQ(with_spread(3414.6, 73.0), "3415 ± 73");
  EXPECT_EQ(with_spread(3414.6, 730.0), "3410 ± 730");  // tens
  EXPECT_EQ(with_spread(-12.345, 0.5), "-12.35 ± 0.50");
}

TEST(SpreadPrecision, RoundingTheSpreadUpToAPowerOfTenDropsAPlace) {
  EXPECT_EQ(with_spread(1.23456, 0.0996), "1.23 ± 0.10");
  EXPECT_EQ(with_spread(12.0, 9.96), "12 ± 10");
}

TEST(SpreadPrecision, AValueRoundedToZeroHasNoSign) {
  EXPECT_EQ(with_spread(-0.0004, 0.01), "0.000 ± 0.010");
}

TEST(SpreadPrecision, ASpreadThatSaysNothingLeavesTheValueToTheCaller) {
  EXPECT_FALSE(with_spread(1.0, 0.0));
  EXPECT_FALSE(with_spread(1.0, -0.1));
  EXPECT_FALSE(with_spread(1.0, std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(with_spread(1.0, std::nan("")));
  EXPECT_FALSE(with_spread(std::nan(""), 0.1));
  EXPECT_EQ(spread_text(1.2749), "1.3");
  EXPECT_EQ(spread_text(0.0), "0");
  EXPECT_EQ(spread_text(std::numeric_limits<double>::infinity()), "inf");
}

}  // namespace
}  // namespace palpactl
