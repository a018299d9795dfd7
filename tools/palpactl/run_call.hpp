// A run on palpad as `palpactl explore` makes it (cmd_explore.cpp): the method called with its
// progress shown live (subscribe, progress_view.hpp), Ctrl-C asking palpad to abort the run, and
// the result printed (or as JSON with --json); the exit code is the run's (run_text.hpp).
// `palpactl calibrate pads` runs `calibrate_pad` through it.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>
#include <iosfwd>
#include <string>

#include "tools/palpactl/command.hpp"

namespace palpactl {

int run_with_progress(const GlobalOptions& global, const std::string& method,
                      const nlohmann::json& params, std::chrono::milliseconds timeout,
                      const std::function<void(std::ostream&, const nlohmann::json&)>& print);

}  // namespace palpactl
