// Recognition on the realistic world (issue 19 item 4): 4 trials of each of the 7 thesis objects,
// each recorded from a fresh in-process world with config/catalog.yaml's realism block on (the
// effects outside physics.md's model, docs/sim.md "The realistic world") and estimated as `palpactl
// estimate` does, then held to the bounds the shared traces are held to
// (tests/recognition/cross_validation_bounds.hpp). A trial's seed
// draws the world (noise, drifts, crosstalk, offsets): one seed per trial index, shared by the
// objects, as one cell's sensors are shared by every object of a day; and each trial index grips
// and slides with its own forces, as the shared recognition traces do. The tables are printed
// (docs/recognition.md "On the realistic world").
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "estimation/recognition/evaluation.hpp"
#include "estimation/recognition/from_estimate.hpp"
#include "tests/recognition/cross_validation_bounds.hpp"
#include "tests/sim/world_helpers.hpp"
#include "tools/sim/world/trace_recorder.hpp"

namespace palpa::recognition {
namespace {

using testing::kTrials;
const char* const kObjects[testing::kObjects] = {"balea",      "box_1",     "box_2", "box_3",
                                                 "denkmit_er", "denkmit_m", "finish"};
constexpr std::uint64_t kFirstSeed = 3001;  // not the coverage test's 5000… nor the docs' 1000…
// N, per trial index: the rotate grip and the slide grip (RecordingPlan's defaults are 8 and 4).
constexpr double kGripForce[kTrials] = {7.0, 8.0, 9.0, 10.0};
constexpr double kSlideGrip[kTrials] = {3.0, 3.5, 4.0, 5.0};

class RealisticRecognition : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data = new std::vector<LabelledFeatures>();
    const sim::Catalog catalog = sim::testing::shipped_catalog();
    ASSERT_TRUE(catalog.realism.enabled) << "config/catalog.yaml's realism block is off";
    for (const char* object : kObjects) {
      for (int t = 0; t < kTrials; ++t) {
        const std::uint64_t seed = kFirstSeed + static_cast<std::uint64_t>(t);
        const std::string run = std::string(object) + " seed " + std::to_string(seed);
        auto config = sim::world_config(catalog, object, seed);
        ASSERT_TRUE(config) << run << ": " << config.error().message;
        sim::World world(*config);
        sim::RecordingPlan plan;
        plan.grip_force = kGripForce[t];
        plan.slide_grip = kSlideGrip[t];
        auto trace = sim::record_exploration(world, plan);
        ASSERT_TRUE(trace) << run << ": " << trace.error().message;
        auto tf = features_of_trace(*trace, run);
        ASSERT_TRUE(tf.label) << run;
        ASSERT_EQ(*tf.label, object) << run;
        auto scaled = scale(tf.features);
        ASSERT_TRUE(scaled) << run << ": " << scaled.error().message;
        data->push_back({*tf.label, tf.features});
      }
    }
  }
  static void TearDownTestSuite() {
    delete data;
    data = nullptr;
  }
  void SetUp() override {
    ASSERT_EQ(data->size(), std::size(kObjects) * kTrials) << "a recording failed (above)";
  }
  static std::vector<LabelledFeatures>* data;
};

std::vector<LabelledFeatures>* RealisticRecognition::data = nullptr;

TEST_F(RealisticRecognition, LeaveOneTrialOutBesideTheThesisBaseline) {
  testing::expect_leave_one_trial_out_bounds(*data);
}

TEST_F(RealisticRecognition, LeftOutObjectsComeBackUnknown) {
  testing::expect_leave_one_object_out_bounds(*data);
}

}  // namespace
}  // namespace palpa::recognition
