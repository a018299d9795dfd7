// Shared pieces of the fingertip session tests: simulated fingers from config/fingers/ and a loop
// that runs the io_context until a condition holds.
#pragma once

#include "drivers/tactile/calibration.hpp"
#include "drivers/tactile/linear_calibration.hpp"
#include "tests/common/run_until.hpp"
#include "tools/sim/tactile/finger_emulator.hpp"
#include "tools/sim/tactile/finger_model.hpp"

#include <chrono>
#include <functional>
#include <string>

namespace tactile_test {

namespace tt = palpa::tactile;
namespace st = palpa::sim::tactile;

inline std::string finger_file(const std::string& name) {
  return std::string(PALPA_SOURCE_DIR) + "/config/fingers/" + name;
}

using palpa::test::run_until;  // tests/common/run_until.hpp

// Quantisation bound of a linear calibration C: each de-biased taxel is off by at most one count
// (half a count in the sample, half in the bias average of identical samples), so axis i is off
// by at most Σ_j |C_ij| · 3.3/4096.
inline tt::Wrench quantisation_bound(const tt::LinearMatrix& c) {
  return c.cwiseAbs().rowwise().sum() * tt::kVoltsPerCount;
}

inline tt::LinearMatrix load_matrix(const std::string& path) {
  auto text = tt::read_text_file(path);
  auto lin = tt::LinearCalibration::parse(text.ok() ? *text : std::string(), path);
  return lin.ok() ? lin->matrix() : tt::LinearMatrix::Zero();
}

}  // namespace tactile_test
