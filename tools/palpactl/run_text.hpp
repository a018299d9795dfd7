// How palpactl shows a run result of palpad (`explore`, `run`): the run line (id, status, reason,
// capture), then the estimate as `palpactl estimate` shows it.
#pragma once

#include <nlohmann/json.hpp>

#include <iosfwd>

namespace palpactl {

// `result` is the interfaces.md shape with run_id, status, reason and capture. Returns false when
// it is not that shape (the reason printed instead).
bool print_run_result(std::ostream& out, const nlohmann::json& result);

// The exit code a run result gives: 0 finished, 1 aborted or interrupted.
int run_exit_code(const nlohmann::json& result);

}  // namespace palpactl
