#include "estimation/levenberg_marquardt.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>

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
  return true;
}

}  // namespace

LmResult levenberg_marquardt(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& r,
                             const Eigen::VectorXd& start, const Eigen::VectorXd& scale,
                             int max_iterations) {
  LmResult out;
  out.parameters = start;
  Eigen::VectorXd res = r(start);
  if (res.size() == 0) {
    return out;
  }
  const Eigen::Index m = res.size();
  double cost = res.squaredNorm();
  double lambda = 1e-3;
  Eigen::MatrixXd j;
  for (int it = 0; it < max_iterations; ++it) {
    if (!jacobian(r, out.parameters, scale, m, j)) {
      break;
    }
    const Eigen::MatrixXd jtj = j.transpose() * j;
    const Eigen::VectorXd g = j.transpose() * res;
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries) {
      Eigen::MatrixXd h = jtj;
      h.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-30);
      const Eigen::VectorXd step = -h.ldlt().solve(g);
      const Eigen::VectorXd trial = out.parameters + step;
      const Eigen::VectorXd trial_res = r(trial);
      if (trial_res.size() == m && trial_res.allFinite() && trial_res.squaredNorm() < cost) {
        const double previous = cost;
        out.parameters = trial;
        res = trial_res;
        cost = trial_res.squaredNorm();
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = true;
        if (previous - cost < 1e-12 * (1.0 + cost) ||
            (step.cwiseQuotient(scale).cwiseAbs().maxCoeff() < 1e-10)) {
          out.converged = true;
        }
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) {
      out.converged = true;  // no step lowers the cost: a minimum at this precision
      break;
    }
    if (out.converged) {
      break;
    }
  }
  out.cost = cost;
  if (jacobian(r, out.parameters, scale, m, j)) {
    out.covariance = (j.transpose() * j).inverse();
  }
  return out;
}

}  // namespace palpa::estimation
