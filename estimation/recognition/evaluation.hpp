// Cross-validation of the recogniser on labelled explorations: leave-one-trial-out (closed set)
// and leave-one-object-out (open set). palpactl model evaluate and the tests call these.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "estimation/recognition/recognizer.hpp"

namespace palpa::recognition {

struct ClosedSetEvaluation {
  std::vector<std::string> classes;  // sorted labels
  // confusion[truth][predicted]; predicted == classes.size() is "unknown". `gated` is the full
  // recogniser, `forest` the forest's most probable class alone (the open-set gate off).
  std::vector<std::vector<int>> gated;
  std::vector<std::vector<int>> forest;
  std::vector<double> gated_accuracy;  // per class, share of its trials labelled right
  std::vector<double> forest_accuracy;
  double mean_gated_accuracy = 0.0;  // mean over classes
  double mean_forest_accuracy = 0.0;
  // Mean over classes of the forest's probability for the true class: how sure the votes are,
  // where the accuracies alone saturate.
  double mean_true_probability = 0.0;
  int tests = 0;
  int wrongly_unknown = 0;  // known trials the gate called unknown
};

// Each exploration in turn is left out, the model trained on all the others (so every object
// keeps its other trials) and the left-out one recognised. Needs two trials of every object.
Result<ClosedSetEvaluation> leave_one_trial_out(std::span<const LabelledFeatures> examples,
                                                const RecognitionConfig& config);

struct OpenSetEvaluation {
  std::vector<std::string> classes;
  std::vector<double> unknown_share;  // per left-out object: share of its tests called unknown
  std::vector<double>
      known_unknown_share;  // per left-out object: held-out known trials called unknown
  double mean_unknown_share = 0.0;
  double known_wrongly_unknown_share = 0.0;  // over all held-out known trials
  int unknown_tests = 0;
  int known_tests = 0;
};

// For every object O and every trial index k: the model is trained on the other objects without
// their k-th trial; O's trials (which should come back unknown) and the others' k-th trials
// (which should not) are recognised. Needs three objects and two trials of every object.
Result<OpenSetEvaluation> leave_one_object_out(std::span<const LabelledFeatures> examples,
                                               const RecognitionConfig& config);

}  // namespace palpa::recognition
