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
#include "tests/recognition/cross_validation_bounds.hpp"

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
  testing::expect_leave_one_trial_out_bounds(*data);
}

TEST_F(RecognitionTraces, LeftOutObjectsComeBackUnknown) {
  testing::expect_leave_one_object_out_bounds(*data);
}

}  // namespace
}  // namespace palpa::recognition
