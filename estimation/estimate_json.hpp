// Estimate <-> the JSON of interfaces.md ("Result of estimate / explore / run with --json").
#pragma once

#include <nlohmann/json.hpp>

#include "estimation/estimate.hpp"
#include "palpa/result.hpp"

namespace palpa::estimation {

nlohmann::json to_json(const Estimate& estimate);

// Strict: a member of the wrong type or a missing required member is an error naming it; unknown
// members (e.g. "run_id" of explore) are ignored.
Result<Estimate> estimate_from_json(const nlohmann::json& json);

}  // namespace palpa::estimation
