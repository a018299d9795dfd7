// Levenberg–Marquardt with a status, and a rank-revealing covariance (levenberg_marquardt.hpp).
#include "estimation/levenberg_marquardt.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <cmath>
#include <limits>

namespace palpa::estimation {
namespace {

bool jacobian(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& r,
              const Eigen::VectorXd& x, const Eigen::VectorXd& scale, Eigen::Index m,
              Eigen::MatrixXd& j) {
  j.resize(m, x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const double h = scale(k) * 1e-6;
    Eigen::VectorXd xp = x;
    Eigen::VectorXd xm = x;
    xp(k) += h;
    xm(k) -= h;
    const Eigen::VectorXd rp = r(xp);
    const Eigen::VectorXd rm = r(xm);
    if (rp.size() != m || rm.size() != m) {
      return false;
    }
    j.col(k) = (rp - rm) / (2.0 * h);
  }
  return j.allFinite();
}

// Gauss–Newton gain (relative to the cost) below which the iteration has converged, and (relative
// to 1 + cost) below which a point where no step helps is taken for a minimum at rounding
// precision.
constexpr double kGainTolerance = 1e-10;
constexpr double kStuckGainTolerance = 1e-6;

}  // namespace

const char* to_string(LmStatus status) {
  switch (status) {
    case LmStatus::kConverged:
      return "converged";
    case LmStatus::kStepLimit:
      return "step limit reached while the cost was still falling";
    case LmStatus::kNoImprovement:
      return "no step lowers the cost away from a minimum";
    case LmStatus::kSingular:
      return "singular Jacobian: the data do not determine every parameter";
    case LmStatus::kInvalidStart:
      return "start outside the model's domain";
  }
  return "?";
}

LmResult levenberg_marquardt(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& r,
                             const Eigen::VectorXd& start, const Eigen::VectorXd& scale,
                             int max_iterations) {
  LmResult out;
  out.parameters = start;
  Eigen::VectorXd res = r(start);
  if (res.size() == 0 || !res.allFinite()) {
    out.status = LmStatus::kInvalidStart;
    return out;
  }
  const Eigen::Index m = res.size();
  double cost = res.squaredNorm();
  double lambda = 1e-3;
  Eigen::MatrixXd j;
  out.status = LmStatus::kStepLimit;
  // The Gauss–Newton step's predicted gain gᵀ(JᵀJ)⁺g: the iteration has converged when it is
  // nil, not merely when a (heavily damped) step changes the cost by little.
  auto predicted_gain = [](const Eigen::MatrixXd& jtj, const Eigen::VectorXd& g) {
    return g.dot(jtj.completeOrthogonalDecomposition().solve(g));
  };
  for (int it = 0; it < max_iterations; ++it) {
    out.iterations = it;
    if (!jacobian(r, out.parameters, scale, m, j)) {
      // The central difference leaves the domain: no step from here can be judged.
      out.status = LmStatus::kNoImprovement;
      break;
    }
    const Eigen::MatrixXd jtj = j.transpose() * j;
    const Eigen::VectorXd g = j.transpose() * res;
    const double gain = predicted_gain(jtj, g);
    if (std::isfinite(gain) && gain <= kGainTolerance * cost) {
      out.status = LmStatus::kConverged;
      break;
    }
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries) {
      Eigen::MatrixXd h = jtj;
      h.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-30);
      const Eigen::VectorXd step = -h.ldlt().solve(g);
      const Eigen::VectorXd trial = out.parameters + step;
      const Eigen::VectorXd trial_res = r(trial);
      if (step.allFinite() && trial_res.size() == m && trial_res.allFinite() &&
          trial_res.squaredNorm() < cost) {
        out.parameters = trial;
        res = trial_res;
        cost = trial_res.squaredNorm();
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) {
      // No step lowers the cost. At a minimum to rounding the predicted gain is within the
      // residuals' rounding; elsewhere the solver is stuck (a domain edge, a bad Jacobian).
      out.status = std::isfinite(gain) && gain <= kStuckGainTolerance * (1.0 + cost)
                       ? LmStatus::kConverged
                       : LmStatus::kNoImprovement;
      break;
    }
  }
  out.cost = cost;
  if (!jacobian(r, out.parameters, scale, m, j)) {
    out.status = LmStatus::kSingular;
    return out;
  }
  // Rank-revealing covariance: J D⁻¹ with unit columns, its SVD, (JᵀJ)⁻¹ = D⁻¹ V S⁻² Vᵀ D⁻¹.
  const Eigen::VectorXd norms = j.colwise().norm().transpose();
  if (!(norms.minCoeff() > 0.0)) {
    out.condition_number = std::numeric_limits<double>::infinity();
    out.status = LmStatus::kSingular;
    return out;
  }
  const Eigen::MatrixXd scaled = j * norms.cwiseInverse().asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  out.condition_number =
      s(s.size() - 1) > 0.0 ? s(0) / s(s.size() - 1) : std::numeric_limits<double>::infinity();
  if (!(out.condition_number <= kLmMaxCondition) || m < j.cols()) {
    out.status = LmStatus::kSingular;
    return out;
  }
  const Eigen::MatrixXd v_over_s = svd.matrixV() * s.cwiseInverse().asDiagonal();
  out.covariance = norms.cwiseInverse().asDiagonal() * (v_over_s * v_over_s.transpose()) *
                   norms.cwiseInverse().asDiagonal();
  return out;
}

}  // namespace palpa::estimation
