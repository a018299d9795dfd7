// How palpactl shows a pad calibration: `status`'s "pad_calibration" section (the calibration in
// use and its age, or the configured pad) and the calibration a `calibrate pads` run stored.
// Pure functions on palpad's JSON (docs/interfaces.md), tested without a palpad.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace palpactl {

// One line, without its end: "pad calibration 3 from run 12, 2026-12-24T10:31:02.123Z (2h 5m
// ago): quadratic k 6.2e+06 ± 0.4 %, n 2" or "pad calibration: none: the configured
// explorer.pad_k 5.3e+06 ± 20 % (palpactl calibrate pads)".
std::string pad_calibration_line(const nlohmann::json& section);

// "2h 5m" from seconds: the two largest units.
std::string age_text(double seconds);

}  // namespace palpactl
