// A recognition as the JSON of interfaces.md ("Result of recognize"): what `palpactl recognize
// --json` prints per trace, and the `recognition` member palpad adds to a run result and answers
// the `recognize` socket method with (docs/recognition.md).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "estimation/estimate.hpp"
#include "estimation/recognition/recognizer.hpp"

namespace palpa::recognition {

// {"trace", "label" (null when unknown), "probability" (null when unknown), "unknown",
//  "candidates": [{"label", "probability"}...], "open_set": {"nearest", "distance2", "bound2"}}.
// A distance that is not finite (no comparable object) is null.
nlohmann::json to_json(const Recognition& recognition, const std::string& trace);

// The training hyperparameters of `c`, in the model file's order: the model file's
// "hyperparameters" (model_file.cpp adds training_samples) and `palpactl model features`' "palpa"
// and "thesis" members. A template for nlohmann::json and nlohmann::ordered_json alike.
template <class Json>
Json config_json(const RecognitionConfig& c) {
  return {{"method", std::string(method_name(c.method))},
          {"n_trees", c.forest.n_trees},
          {"max_depth", c.forest.max_depth},
          {"min_sample_count", c.forest.min_sample_count},
          {"active_var_count", c.forest.active_var_count},
          {"samples_per_estimate", c.samples_per_estimate},
          {"thesis_samples_per_estimate", c.thesis_samples_per_estimate},
          {"thesis_relative_noise", c.thesis_relative_noise},
          {"open_set_quantile", c.open_set_quantile},
          {"min_spread_log_mass", c.min_spread_log_mass},
          {"min_spread_log_stiffness", c.min_spread_log_stiffness},
          {"min_spread_mu", c.min_spread_mu},
          {"seed", c.seed}};
}

// An estimate through features_from() and the model: what palpad does after each finished run.
// Fails with scale()'s reason, the estimate's warnings appended, when the estimate lacks a feature.
Result<Recognition> recognize_estimate(const Recognizer& model,
                                       const estimation::Estimate& estimate);

}  // namespace palpa::recognition
