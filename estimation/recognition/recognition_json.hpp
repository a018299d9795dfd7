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

// An estimate through features_from() and the model: what palpad does after each finished run.
// Fails with scale()'s reason, the estimate's warnings appended, when the estimate lacks a feature.
Result<Recognition> recognize_estimate(const Recognizer& model,
                                       const estimation::Estimate& estimate);

}  // namespace palpa::recognition
