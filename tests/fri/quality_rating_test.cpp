// The emulator's documented quality rule (quality_rating.hpp, docs/fri.md).
#include "tools/sim/fri/quality_rating.hpp"

#include <gtest/gtest.h>

namespace palpa::sim::fri {
namespace {

using palpa::fri::Quality;

TEST(FriQualityRating, StartsPoorAndRisesWithPromptAnswers) {
  QualityRating r(QualityRule{});  // window 100, good ≤ 2 bad, fair ≤ 10 bad
  EXPECT_EQ(r.quality(), Quality::kPoor);
  for (int i = 0; i < 89; ++i) {
    r.add(Answer::kPrompt);
  }
  EXPECT_EQ(r.quality(), Quality::kPoor);  // 11 "missed" left in the window
  r.add(Answer::kPrompt);
  EXPECT_EQ(r.quality(), Quality::kFair);  // 10
  for (int i = 0; i < 8; ++i) {
    r.add(Answer::kPrompt);
  }
  EXPECT_EQ(r.quality(), Quality::kGood);  // 2
  r.add(Answer::kPrompt);
  r.add(Answer::kPrompt);
  EXPECT_EQ(r.quality(), Quality::kExcellent);
}

TEST(FriQualityRating, SlowAnswersCostExcellence) {
  QualityRating r(QualityRule{});
  for (int i = 0; i < 100; ++i) {
    r.add(Answer::kPrompt);
  }
  r.add(Answer::kSlow);
  EXPECT_EQ(r.quality(), Quality::kExcellent);
  r.add(Answer::kSlow);
  EXPECT_EQ(r.quality(), Quality::kGood);
}

TEST(FriQualityRating, ConsecutiveMissesArePoorAtOnce) {
  QualityRating r(QualityRule{});
  for (int i = 0; i < 100; ++i) {
    r.add(Answer::kPrompt);
  }
  for (int i = 0; i < 4; ++i) {
    r.add(Answer::kMissed);
  }
  EXPECT_EQ(r.quality(), Quality::kFair);
  r.add(Answer::kLate);
  EXPECT_EQ(r.quality(), Quality::kPoor);  // 5 in a row
  r.add(Answer::kPrompt);
  EXPECT_EQ(r.quality(), Quality::kFair);  // still 5 bad in the window
}

TEST(FriQualityRating, ScatteredLateAnswers) {
  QualityRating r(QualityRule{});
  for (int i = 0; i < 100; ++i) {
    r.add(i % 10 == 0 ? Answer::kLate : Answer::kPrompt);
  }
  EXPECT_EQ(r.quality(), Quality::kFair);  // 10 bad
  r.add(Answer::kLate);
  EXPECT_EQ(r.quality(), Quality::kFair);  // the oldest (bad) left, 10 again
  r.add(Answer::kLate);
  EXPECT_EQ(r.quality(), Quality::kPoor);  // 11
}

}  // namespace
}  // namespace palpa::sim::fri
