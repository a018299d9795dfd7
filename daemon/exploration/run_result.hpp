// The run result of the socket interface (`explore`, `run` with --json): the estimate's members
// plus run_id, status, reason, capture and recognition (the recognize JSON palpad made after the
// run, or null: no model configured, the run did not finish, or its estimate lacked a feature).
#pragma once

#include <nlohmann/json.hpp>

#include "store/store.hpp"

namespace palpa::daemon {

nlohmann::json run_result_json(const store::RunInfo& run, const nlohmann::json& estimate);

}  // namespace palpa::daemon
