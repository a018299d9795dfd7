// Recognition on the recognition traces (4 trials of each of the 7 thesis objects, written by an
// independent simulator): the estimators' features, cross-validated as palpactl model evaluate
// does. What issue 9 requires: leave-one-trial-out mean accuracy >= 98 %, the thesis baseline
// beside it, left-out objects unknown >= 90 % of the time, known objects wrongly unknown <= 5 %.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "estimation/recognition/evaluation.hpp"
#include "estimation/recognition/from_estimate.hpp"
#include "estimation/trace.hpp"

namespace palpa::recognition {
namespace {

namespace fs = std::filesystem;

const fs::path kDir = fs::path(PALPA_TEST_DATA_DIR) / "traces" / "recognition";

class RecognitionTraces : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data = new std::vector<LabelledFeatures>();
    std::vector<fs::path> paths;
    if (fs::is_directory(kDir)) {
      for (const auto& e : fs::directory_iterator(kDir)) {
        if (e.path().extension() == ".jsonl") {
          paths.push_back(e.path());
        }
      }
    }
    std::sort(paths.begin(), paths.end());
    for (const auto& p : paths) {
      std::ifstream in(p);
      auto trace = estimation::read_trace(in);
      ASSERT_TRUE(trace) << p << ": " << trace.error().message;
      auto tf = features_of_trace(*trace, p.string());
      ASSERT_TRUE(tf.label) << p;
      ASSERT_TRUE(scale(tf.features)) << p << ": " << scale(tf.features).error().message;
      data->push_back({*tf.label, tf.features});
    }
  }
  static void TearDownTestSuite() {
    delete data;
    data = nullptr;
  }
  void SetUp() override {
    ASSERT_EQ(data->size(), 28u) << "expected the 28 recognition traces in " << kDir;
  }
  static std::vector<LabelledFeatures>* data;
};

std::vector<LabelledFeatures>* RecognitionTraces::data = nullptr;

TEST_F(RecognitionTraces, LeaveOneTrialOutBesideTheThesisBaseline) {
  auto palpa = leave_one_trial_out(*data, RecognitionConfig{});
  ASSERT_TRUE(palpa) << palpa.error().message;
  auto thesis = leave_one_trial_out(*data, RecognitionConfig::thesis());
  ASSERT_TRUE(thesis) << thesis.error().message;
  ASSERT_EQ(palpa->classes.size(), 7u);
  for (std::size_t c = 0; c < palpa->classes.size(); ++c) {
    std::printf("%-12s palpa %5.1f %%  thesis %5.1f %%\n", palpa->classes[c].c_str(),
                100.0 * palpa->gated_accuracy[c], 100.0 * thesis->forest_accuracy[c]);
  }
  std::printf(
      "mean         palpa %5.1f %%  thesis %5.1f %%  (true-class probability %.3f vs %.3f)\n",
      100.0 * palpa->mean_gated_accuracy, 100.0 * thesis->mean_forest_accuracy,
      palpa->mean_true_probability, thesis->mean_true_probability);
  RecordProperty("palpa_mean_accuracy", std::to_string(palpa->mean_gated_accuracy));
  RecordProperty("thesis_mean_accuracy", std::to_string(thesis->mean_forest_accuracy));
  EXPECT_GE(palpa->mean_gated_accuracy, 0.98);
  EXPECT_LE(palpa->wrongly_unknown, 1);  // ≤ 5 % of 28
  EXPECT_EQ(thesis->tests, 28);
}

TEST_F(RecognitionTraces, LeftOutObjectsComeBackUnknown) {
  auto ev = leave_one_object_out(*data, RecognitionConfig{});
  ASSERT_TRUE(ev) << ev.error().message;
  for (std::size_t c = 0; c < ev->classes.size(); ++c) {
    std::printf("left out %-12s unknown %5.1f %%  known wrongly unknown %5.1f %%\n",
                ev->classes[c].c_str(), 100.0 * ev->unknown_share[c],
                100.0 * ev->known_unknown_share[c]);
  }
  EXPECT_EQ(ev->unknown_tests, 7 * 4 * 4);
  EXPECT_EQ(ev->known_tests, 7 * 4 * 6);
  EXPECT_GE(ev->mean_unknown_share, 0.90);
  EXPECT_LE(ev->known_wrongly_unknown_share, 0.05);
}

}  // namespace
}  // namespace palpa::recognition
