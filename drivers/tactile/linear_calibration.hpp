// The linear calibration (protocols.md §2.7, REF `LinearCalib/K_<code>.txt`): 6 text rows of 25
// numbers, wrench = K · (v − bias).
#pragma once

#include "drivers/tactile/calibration.hpp"

#include <Eigen/Core>

namespace palpa::tactile {

using LinearMatrix = Eigen::Matrix<double, 6, static_cast<int>(kTaxelCount)>;

class LinearCalibration final : public Calibration {
 public:
  explicit LinearCalibration(const LinearMatrix& k) : k_(k) {}

  // `name` starts every error: "K_F401.txt: row 3: 24 numbers, expected 25".
  static Result<LinearCalibration> parse(std::string_view text, const std::string& name);

  void evaluate(const Volts& debiased, Wrench& wrench) const noexcept override {
    wrench.noalias() = k_ * debiased;
  }
  std::string_view kind() const noexcept override { return "linear"; }
  const LinearMatrix& matrix() const noexcept { return k_; }

  // The file text for `k` (%.10E, one row per line), as parse() reads it.
  static std::string format(const LinearMatrix& k);

 private:
  LinearMatrix k_;
};

}  // namespace palpa::tactile
