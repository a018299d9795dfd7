// Calibration: de-biased volts (25, slot order) → wrench [Fx, Fy, Fz, Mx, My, Mz] (protocols.md
// §2.7). Two file formats: the linear 6×25 matrix (REF `K_<code>.txt`) and the neural network
// `NET_FILE.txt` (SLL V2). Loading validates everything and may allocate; evaluate() allocates
// nothing.
#pragma once

#include "drivers/tactile/types.hpp"
#include "palpa/result.hpp"

#include <memory>
#include <string>
#include <string_view>

namespace palpa::tactile {

class Calibration {
 public:
  Calibration() = default;
  Calibration(const Calibration&) = default;
  Calibration& operator=(const Calibration&) = default;
  virtual ~Calibration() = default;
  // No allocation, no exception, no I/O: runs once per frame.
  virtual void evaluate(const Volts& debiased, Wrench& wrench) const noexcept = 0;
  virtual std::string_view kind() const noexcept = 0;  // "linear" or "network"
};

enum class CalibrationFormat {
  kAuto,  // by the file name: NET_FILE*.txt is a network, anything else the linear matrix
  kLinear,
  kNetwork,
};

// Reads and validates a calibration file; errors start with the path.
Result<std::unique_ptr<Calibration>> load_calibration(
    const std::string& path, CalibrationFormat format = CalibrationFormat::kAuto);

// Reads a whole text file; errors name the path.
Result<std::string> read_text_file(const std::string& path);

}  // namespace palpa::tactile
