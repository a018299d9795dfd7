// What issue 9 requires of recognition on 4 trials of each of the 7 thesis objects, cross-validated
// as `palpactl model evaluate --open-set` does, with the tables printed: leave-one-trial-out mean
// accuracy >= 98 % and known trials wrongly unknown <= 5 % (the thesis baseline beside it),
// left-out objects unknown >= 90 % and held-out known trials wrongly unknown <= 5 %. Held on the
// shared recognition traces (tests/recognition/traces_test.cpp) and on the realistic world
// (tests/sim/realistic_recognition_test.cpp).
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "estimation/recognition/evaluation.hpp"

namespace palpa::recognition::testing {

constexpr int kObjects = 7;
constexpr int kTrials = 4;

inline void expect_leave_one_trial_out_bounds(const std::vector<LabelledFeatures>& data) {
  auto palpa = leave_one_trial_out(data, RecognitionConfig{});
  ASSERT_TRUE(palpa) << palpa.error().message;
  auto thesis = leave_one_trial_out(data, RecognitionConfig::thesis());
  ASSERT_TRUE(thesis) << thesis.error().message;
  ASSERT_EQ(palpa->classes.size(), static_cast<std::size_t>(kObjects));
  for (std::size_t c = 0; c < palpa->classes.size(); ++c) {
    std::printf("%-12s palpa %5.1f %%  forest alone %5.1f %%  thesis %5.1f %%\n",
                palpa->classes[c].c_str(), 100.0 * palpa->gated_accuracy[c],
                100.0 * palpa->forest_accuracy[c], 100.0 * thesis->forest_accuracy[c]);
  }
  std::printf(
      "mean         palpa %5.1f %%  thesis %5.1f %%  (true-class probability %.3f vs %.3f); "
      "known wrongly unknown %d of %d\n",
      100.0 * palpa->mean_gated_accuracy, 100.0 * thesis->mean_forest_accuracy,
      palpa->mean_true_probability, thesis->mean_true_probability, palpa->wrongly_unknown,
      palpa->tests);
  ::testing::Test::RecordProperty("palpa_mean_accuracy",
                                  std::to_string(palpa->mean_gated_accuracy));
  ::testing::Test::RecordProperty("thesis_mean_accuracy",
                                  std::to_string(thesis->mean_forest_accuracy));
  EXPECT_GE(palpa->mean_gated_accuracy, 0.98);
  EXPECT_LE(palpa->wrongly_unknown, 1);  // ≤ 5 % of 28
  EXPECT_EQ(thesis->tests, kObjects * kTrials);
}

inline void expect_leave_one_object_out_bounds(const std::vector<LabelledFeatures>& data) {
  auto ev = leave_one_object_out(data, RecognitionConfig{});
  ASSERT_TRUE(ev) << ev.error().message;
  for (std::size_t c = 0; c < ev->classes.size(); ++c) {
    std::printf("left out %-12s unknown %5.1f %%  known wrongly unknown %5.1f %%\n",
                ev->classes[c].c_str(), 100.0 * ev->unknown_share[c],
                100.0 * ev->known_unknown_share[c]);
  }
  EXPECT_EQ(ev->unknown_tests, kObjects * kTrials * kTrials);
  EXPECT_EQ(ev->known_tests, kObjects * kTrials * (kObjects - 1));
  EXPECT_GE(ev->mean_unknown_share, 0.90);
  EXPECT_LE(ev->known_wrongly_unknown_share, 0.05);
}

}  // namespace palpa::recognition::testing
