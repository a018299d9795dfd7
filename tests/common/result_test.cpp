#include "palpa/result.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace {

palpa::Result<int> parse_positive(int v) {
  if (v <= 0) {
    return palpa::fail("must be positive, got " + std::to_string(v));
  }
  return v;
}

TEST(Result, CarriesValueOrError) {
  auto good = parse_positive(3);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  auto bad = parse_positive(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "must be positive, got -1");
}

enum class Code { kShort, kCrc };

TEST(Result, CustomErrorTypeAndMoveOnlyValue) {
  palpa::Result<std::unique_ptr<int>, Code> r = std::make_unique<int>(7);
  ASSERT_TRUE(r);
  auto p = std::move(r).value();
  EXPECT_EQ(*p, 7);
  palpa::Result<std::unique_ptr<int>, Code> e = palpa::fail(Code::kCrc);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error(), Code::kCrc);
}

TEST(Result, VoidStatus) {
  palpa::Status ok;
  EXPECT_TRUE(ok.ok());
  palpa::Status bad = palpa::fail("nope");
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "nope");
}

}  // namespace
