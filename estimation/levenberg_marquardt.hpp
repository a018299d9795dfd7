// A small Levenberg–Marquardt solver for the few-parameter fits of the pad and stiffness models.
#pragma once

#include <Eigen/Core>

#include <functional>

namespace palpa::estimation {

struct LmResult {
  Eigen::VectorXd parameters;
  Eigen::MatrixXd covariance;  // (JᵀJ)⁻¹ of the whitened residuals at the solution
  double cost = 0.0;           // sum of squared (whitened) residuals
  bool converged = false;
};

// Minimises |r(θ)|² from `start`; the Jacobian by central differences with step `scale`·1e-6 per
// parameter. `r` returns an empty vector where θ is outside the model's domain.
LmResult levenberg_marquardt(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& r,
                             const Eigen::VectorXd& start, const Eigen::VectorXd& scale,
                             int max_iterations = 100);

}  // namespace palpa::estimation
