// A small Levenberg–Marquardt solver for the few-parameter fits of the pad and stiffness models.
// It says how it ended, and its covariance is empty where the Jacobian at the solution does not
// determine every parameter: a caller turns anything but kConverged into a warning, and an empty
// covariance into an unusable value.
#pragma once

#include <Eigen/Core>

#include <functional>

namespace palpa::estimation {

enum class LmStatus {
  kConverged,  // the cost stopped falling, or no step can lower it and the predicted gain is nil
  kStepLimit,  // max_iterations reached while the cost was still falling
  kNoImprovement,  // no step lowers the cost although the model predicts a gain: not a minimum
  kSingular,       // the Jacobian at the solution is rank deficient: no covariance
  kInvalidStart,   // r(start) is outside the model's domain
};
const char* to_string(LmStatus status);

struct LmResult {
  Eigen::VectorXd parameters;
  // (JᵀJ)⁻¹ of the whitened residuals at the solution; empty where J is rank deficient (after
  // scaling every column to unit length, a condition number above kLmMaxCondition).
  Eigen::MatrixXd covariance;
  double cost = 0.0;  // sum of squared (whitened) residuals
  LmStatus status = LmStatus::kInvalidStart;
  double condition_number = 0.0;  // column-scaled, of J at the solution
  int iterations = 0;

  bool converged() const { return status == LmStatus::kConverged; }
  bool has_covariance() const { return covariance.size() > 0 && covariance.allFinite(); }
};

// Beyond this column-scaled condition of J, (JᵀJ)⁻¹ carries no significant digit (its condition
// is the square: 1e16, the reciprocal of double's epsilon).
inline constexpr double kLmMaxCondition = 1e8;

// Minimises |r(θ)|² from `start`; the Jacobian by central differences with step `scale`·1e-6 per
// parameter. `r` returns an empty vector where θ is outside the model's domain.
LmResult levenberg_marquardt(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& r,
                             const Eigen::VectorXd& start, const Eigen::VectorXd& scale,
                             int max_iterations = 100);

}  // namespace palpa::estimation
