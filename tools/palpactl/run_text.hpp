// How palpactl shows a run result of palpad (`explore`, `run`): the run line (id, status, reason,
// capture), then the estimate as `palpactl estimate` shows it, then the recognised object when
// palpad recognised it.
#pragma once

#include <nlohmann/json.hpp>

#include <iosfwd>

namespace palpactl {

// `result` is the interfaces.md shape with run_id, status, reason and capture. Returns false when
// it is not that shape (the reason printed instead).
bool print_run_result(std::ostream& out, const nlohmann::json& result);

// The `recognition` member of a run result (or a `recognize` answer): the object or `unknown`, the
// nearest known object with its squared distance and bound, and the forest's candidates.
void print_recognition(std::ostream& out, const nlohmann::json& recognition);

// The exit code a run result gives: 0 finished, 1 aborted or interrupted.
int run_exit_code(const nlohmann::json& result);

}  // namespace palpactl
