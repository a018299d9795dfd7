#include "estimation/mass_com.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>

#include "robot/kinematics.hpp"

namespace palpa::estimation {

std::vector<PoseMean> average_poses(const std::vector<PoseSample>& samples) {
  std::vector<PoseMean> poses;
  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  for (std::size_t i = 0; i < samples.size();) {
    std::size_t j = i;
    PoseMean p;
    p.gravity = samples[i].gravity;
    while (j < samples.size() && samples[j].pose == samples[i].pose) {
      p.wrench += samples[j].wrench;
      ++j;
    }
    p.samples = j - i;
    p.wrench /= static_cast<double>(p.samples);
    poses.push_back(p);
    ranges.emplace_back(i, j);
    i = j;
  }
  Wrench sum_sq = Wrench::Zero();
  std::size_t dof = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    for (std::size_t i = ranges[k].first; i < ranges[k].second; ++i) {
      sum_sq += (samples[i].wrench - poses[k].wrench).cwiseAbs2();
    }
    dof += poses[k].samples - 1;
  }
  // A floor keeps the weights finite on noise-free (synthetic) data.
  const Wrench per_sample =
      (dof > 0 ? Wrench(sum_sq / static_cast<double>(dof)) : Wrench(Wrench::Ones()))
          .cwiseMax(1e-18);
  for (auto& p : poses) {
    p.variance = per_sample / static_cast<double>(p.samples);
  }
  return poses;
}

Eigen::Matrix<double, 6, 10> mass_com_design(const Eigen::Vector3d& g) {
  Eigen::Matrix<double, 6, 10> a = Eigen::Matrix<double, 6, 10>::Zero();
  a.block<3, 1>(0, 0) = g;
  a.block<3, 3>(0, 4) = Eigen::Matrix3d::Identity();
  a.block<3, 3>(3, 1) = -skew(g);
  a.block<3, 3>(3, 7) = Eigen::Matrix3d::Identity();
  return a;
}

double column_scaled_condition(const Eigen::MatrixXd& a) {
  Eigen::MatrixXd scaled = a;
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    const double n = a.col(j).norm();
    if (n > 0.0) {
      scaled.col(j) /= n;
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled);
  const auto& s = svd.singularValues();
  if (s.size() == 0 || s(s.size() - 1) <= 0.0) {
    return std::numeric_limits<double>::infinity();
  }
  return s(0) / s(s.size() - 1);
}

double support_shear_axis_variance(double bound) {
  // E[s²] of U(b/2, b) is (b³ − b³/8)/(3·b/2) = 7b²/12; cos²θ averages 1/2.
  return 7.0 * bound * bound / 24.0;
}

Result<MassComFit> fit_mass_com(const std::vector<PoseMean>& poses, Method method,
                                const MassComOptions& options) {
  const bool with_bias = method == Method::kPalpa;
  const Eigen::Index unknowns = with_bias ? 10 : 4;
  const auto rows = static_cast<Eigen::Index>(6 * poses.size());
  if (rows < unknowns + (with_bias ? 2 : 0)) {
    return fail("rotate: " + std::to_string(poses.size()) + " poses are too few for " +
                std::to_string(unknowns) + " unknowns");
  }
  Eigen::MatrixXd a(rows, unknowns);
  Eigen::VectorXd b(rows);
  Eigen::VectorXd var(rows);
  for (std::size_t p = 0; p < poses.size(); ++p) {
    const auto design = mass_com_design(poses[p].gravity);
    const auto r0 = static_cast<Eigen::Index>(6 * p);
    if (with_bias) {
      a.middleRows(r0, 6) = design;
    } else {
      a.middleRows(r0, 6) = design.leftCols(4);
    }
    b.segment(r0, 6) = poses[p].wrench;
    var.segment(r0, 6) = poses[p].variance;
  }
  MassComFit fit;
  Eigen::VectorXd x;
  if (with_bias) {
    // Weighted LS through the SVD of the whitened system.
    const Eigen::VectorXd w = var.cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd aw = w.asDiagonal() * a;
    const Eigen::VectorXd bw = w.asDiagonal() * b;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(aw, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const auto& s = svd.singularValues();
    if (s(s.size() - 1) <= s(0) * 1e-12) {
      return fail("rotate: the poses do not determine mass, COM and bias (rank deficient)");
    }
    x = svd.solve(bw);
    const Eigen::MatrixXd v_over_s = svd.matrixV() * s.cwiseInverse().asDiagonal();
    fit.covariance = v_over_s * v_over_s.transpose();
    const double chi2 = (aw * x - bw).squaredNorm();
    fit.chi2_per_dof = chi2 / static_cast<double>(rows - unknowns);
    const Eigen::VectorXd residual = aw * x - bw;
    double force_chi2 = 0.0, moment_chi2 = 0.0;
    for (Eigen::Index p = 0; p < static_cast<Eigen::Index>(poses.size()); ++p) {
      force_chi2 += residual.segment(6 * p, 3).squaredNorm();
      moment_chi2 += residual.segment(6 * p + 3, 3).squaredNorm();
    }
    const auto half_rows = static_cast<double>(rows) / 2.0;
    fit.force_chi2_per_row = force_chi2 / half_rows;
    fit.moment_chi2_per_row = moment_chi2 / half_rows;
    fit.com_moved = fit.moment_chi2_per_row >
                    options.pivot_misfit_ratio * std::max(fit.force_chi2_per_row, 1.0);
    // Model errors the noise does not explain widen the spread rather than hide.
    fit.covariance *= std::max(1.0, fit.chi2_per_dof);
    fit.condition_number = column_scaled_condition(aw);
    fit.force_bias = x.segment<3>(4);
    fit.moment_bias = x.segment<3>(7);
  } else {
    // The thesis: x = A⁺ b, unweighted; its spread from the measured pose variances (sandwich).
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(a);
    if (cod.rank() < unknowns) {
      return fail("rotate: the poses do not determine mass and COM (rank deficient)");
    }
    const Eigen::MatrixXd pinv = cod.pseudoInverse();
    x = pinv * b;
    fit.covariance = pinv * var.asDiagonal() * pinv.transpose();
    const Eigen::VectorXd r = a * x - b;
    fit.chi2_per_dof =
        r.cwiseAbs2().cwiseQuotient(var).sum() / static_cast<double>(rows - unknowns);
    fit.condition_number = column_scaled_condition(a);
  }
  fit.mass = x(0);
  fit.mass_std = std::sqrt(fit.covariance(0, 0));
  if (!(std::abs(fit.mass) > 1e-6)) {
    return fail("rotate: estimated mass is zero: no object in the grasp?");
  }
  fit.com = x.segment<3>(1) / fit.mass;
  // r = (m r)/m: Jacobian [−r/m, I/m] on (m, m r).
  Eigen::Matrix<double, 3, 4> jac;
  jac.col(0) = -fit.com / fit.mass;
  jac.rightCols<3>() = Eigen::Matrix3d::Identity() / fit.mass;
  const Eigen::Matrix3d com_cov = jac * fit.covariance.topLeftCorner<4, 4>() * jac.transpose();
  for (int i = 0; i < 3; ++i) {
    fit.com_std(i) = std::sqrt(std::max(0.0, com_cov(i, i)));
    fit.observable[static_cast<std::size_t>(i)] =
        method == Method::kThesis || fit.com_std(i) <= options.com_std_bound;
  }
  return fit;
}

Result<std::vector<PoseMean>> rotate_pose_means(const Trace& trace,
                                                const SensorCorrection& correction,
                                                const SettlingOptions& settling) {
  const auto windows = settled_windows(trace, Phase::kRotate, settling);
  if (windows.empty()) {
    return fail("no rotate phase with settled poses");
  }
  std::vector<PoseSample> samples;
  for (const StepWindow& w : windows) {
    for (std::size_t i = w.begin; i < w.end; ++i) {
      const Sample& s = trace.samples[i];
      Eigen::Matrix3d r;
      if (s.rotation) {
        r = *s.rotation;
      } else if (s.q && trace.header.rotation_flange_grasp) {
        r = grasp_rotation(*s.q, *trace.header.rotation_flange_grasp);
      } else {
        return fail("rotate sample at t=" + std::to_string(s.t) +
                    ": neither R nor q with tool.R_f_g");
      }
      const double d_f = s.width + trace.header.d_offset;
      samples.push_back({w.step, gravity_in_grasp(r),
                         grasp_wrench(correction.apply(s.f1, 1), correction.apply(s.f2, 2), d_f)});
    }
  }
  return average_poses(samples);
}

}  // namespace palpa::estimation
