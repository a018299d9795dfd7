#include "estimation/recognition/recognition_json.hpp"

#include <cmath>

#include "estimation/recognition/from_estimate.hpp"

namespace palpa::recognition {

using nlohmann::json;

json to_json(const Recognition& r, const std::string& trace) {
  json candidates = json::array();
  for (const auto& c : r.candidates) {
    candidates.push_back(
        {{"label", c.label}, {"probability", c.probability}, {"in_bound", c.in_bound}});
  }
  return {{"trace", trace},
          {"label", r.label && !r.unknown ? json(*r.label) : json(nullptr)},
          {"probability", r.unknown ? json(nullptr) : json(r.probability)},
          {"unknown", r.unknown},
          {"candidates", candidates},
          {"open_set",
           {{"nearest", r.nearest.empty() ? json(nullptr) : json(r.nearest)},
            {"distance2", std::isfinite(r.distance2) ? json(r.distance2) : json(nullptr)},
            {"bound2", std::isfinite(r.bound2) ? json(r.bound2) : json(nullptr)}}}};
}

Result<Recognition> recognize_estimate(const Recognizer& model,
                                       const estimation::Estimate& estimate) {
  auto r = model.recognize(features_from(estimate));
  if (!r) {
    // Where the estimators said why a quantity is missing, say it too.
    std::string why = r.error().message;
    for (const auto& w : estimate.warnings) {
      why += "; " + w;
    }
    return fail(why);
  }
  return r;
}

}  // namespace palpa::recognition
