#include "estimation/pad_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/LU>

#include "estimation/levenberg_marquardt.hpp"

namespace palpa::estimation {

std::vector<StepMean> step_means(const Trace& trace, Phase phase,
                                 const SensorCorrection& correction,
                                 const SettlingOptions& settling) {
  std::vector<StepMean> steps;
  double sum_sq = 0.0;
  std::size_t dof = 0;
  for (const StepWindow& w : settled_windows(trace, phase, settling)) {
    StepMean m;
    for (std::size_t i = w.begin; i < w.end; ++i) {
      m.width += trace.samples[i].width;
      m.force += grip_force(trace.samples[i], correction);
    }
    m.samples = w.size();
    m.step_begin = trace.samples[w.first].t;
    m.window_begin = trace.samples[w.begin].t;
    m.window_end = trace.samples[w.end - 1].t;
    m.width /= static_cast<double>(m.samples);
    m.force /= static_cast<double>(m.samples);
    for (std::size_t i = w.begin; i < w.end; ++i) {
      const double d = grip_force(trace.samples[i], correction) - m.force;
      sum_sq += d * d;
    }
    dof += m.samples - 1;
    steps.push_back(m);
  }
  const double per_sample = dof > 0 ? std::max(sum_sq / static_cast<double>(dof), 1e-18) : 1.0;
  for (auto& s : steps) {
    s.force_var = per_sample / static_cast<double>(s.samples);
  }
  return steps;
}

std::optional<double> detect_contact_width(const Trace& trace, const SensorCorrection& correction,
                                           double threshold, int consecutive) {
  int run = 0;
  for (const Sample& s : trace.samples) {
    if (s.phase != Phase::kContact && s.phase != Phase::kPadCalibration &&
        s.phase != Phase::kSqueeze) {
      continue;
    }
    run = grip_force(s, correction) > threshold ? run + 1 : 0;
    if (run >= consecutive) {
      return s.width;
    }
  }
  return std::nullopt;
}

double pad_compression(const PadEstimate& pad, double force) {
  return force > 0.0 ? std::pow(force / pad.k, 1.0 / pad.n) : 0.0;
}

std::optional<SeriesCompliance> series_compliance(const std::vector<StepMean>& steps,
                                                  const PadFitOptions& options) {
  // Ordinary least squares on the widths: the gripper's width readings carry the noise, the step
  // means' forces are precise to a few mN.
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  const double e = options.series_exponent;
  const StepMean* largest = nullptr;
  for (const auto& s : steps) {
    if (s.force <= options.min_force) {
      continue;
    }
    const Eigen::Vector3d row(1.0, -std::pow(s.force, 1.0 / e), -s.force);
    ata += row * row.transpose();
    atb += row * s.width;
    ++n;
    if (largest == nullptr || s.force > largest->force) {
      largest = &s;
    }
  }
  if (n < 4 || !(e > 0.0)) {
    return std::nullopt;
  }
  Eigen::FullPivLU<Eigen::Matrix3d> lu(ata);
  if (!lu.isInvertible()) {
    return std::nullopt;
  }
  const Eigen::Matrix3d inverse = lu.inverse();
  const Eigen::Vector3d th = inverse * atb;
  double rss = 0.0;
  for (const auto& s : steps) {
    if (s.force > options.min_force) {
      const double r = s.width - (th(0) - th(1) * std::pow(s.force, 1.0 / e) - th(2) * s.force);
      rss += r * r;
    }
  }
  SeriesCompliance out;
  out.compliance = th(2);
  out.compliance_std = std::sqrt(std::max(0.0, rss / static_cast<double>(n - 3) * inverse(2, 2)));
  out.force = largest->force;
  out.compression = out.compliance * out.force;
  out.closure = th(0) - largest->width;
  return out;
}

namespace {

Result<PadFit> fit_thesis(const std::vector<StepMean>& steps, std::optional<double> contact) {
  if (!contact) {
    return fail("pad_calibration: the grip force never exceeded the contact threshold");
  }
  // f = k Δ² through the origin: k = Σ f Δ² / Σ Δ⁴.
  double num = 0.0, den = 0.0;
  std::size_t n = 0;
  for (const auto& s : steps) {
    const double d = *contact - s.width;
    if (d <= 0.0) {
      continue;
    }
    num += s.force * d * d;
    den += d * d * d * d;
    ++n;
  }
  if (n < 2 || den <= 0.0) {
    return fail("pad_calibration: fewer than 2 steps beyond the contact width");
  }
  PadFit fit;
  fit.pad.model = "quadratic";
  fit.pad.n = 2.0;
  fit.pad.k = num / den;
  double rss = 0.0;
  for (const auto& s : steps) {
    const double d = *contact - s.width;
    if (d <= 0.0) {
      continue;
    }
    rss += std::pow(s.force - fit.pad.k * d * d, 2);
  }
  fit.pad.std = std::sqrt(rss / static_cast<double>(n > 1 ? n - 1 : 1) / den);
  fit.contact_width = *contact;
  return fit;
}

}  // namespace

Result<PadFit> fit_pad_model(const std::vector<StepMean>& steps, Method method,
                             std::optional<double> thesis_contact_width,
                             const PadFitOptions& options) {
  if (method == Method::kThesis) {
    return fit_thesis(steps, thesis_contact_width);
  }
  std::vector<StepMean> in_contact;
  for (const auto& s : steps) {
    if (s.force > options.min_force) {
      in_contact.push_back(s);
    }
  }
  if (in_contact.size() < 4) {
    return fail("pad_calibration: fewer than 4 steps in contact");
  }
  // Start: n = 2, where √f = √k (w0 − w) is a line in w.
  double sw = 0, sy = 0, sww = 0, swy = 0, n = 0;
  for (const auto& s : in_contact) {
    const double y = std::sqrt(s.force);
    sw += s.width;
    sy += y;
    sww += s.width * s.width;
    swy += s.width * y;
    n += 1;
  }
  const double slope = (n * swy - sw * sy) / (n * sww - sw * sw);
  const double intercept = (sy - slope * sw) / n;
  if (!(slope < 0.0)) {
    return fail("pad_calibration: the grip force does not grow as the gripper closes");
  }
  const double w0_start = -intercept / slope;
  const double k_start = slope * slope;

  // θ = (w0, ln k, n); the exponent fixed at 2 where `free_n` is false.
  auto residuals = [&](bool free_n) {
    return [&, free_n](const Eigen::VectorXd& th) -> Eigen::VectorXd {
      Eigen::VectorXd r(static_cast<Eigen::Index>(in_contact.size()));
      const double k = std::exp(th(1));
      const double e = free_n ? th(2) : 2.0;
      for (std::size_t i = 0; i < in_contact.size(); ++i) {
        const double d = th(0) - in_contact[i].width;
        if (d <= 0.0 || e <= 0.0) {
          return Eigen::VectorXd();
        }
        r(static_cast<Eigen::Index>(i)) =
            (in_contact[i].force - k * std::pow(d, e)) / std::sqrt(in_contact[i].force_var);
      }
      return r;
    };
  };
  const double dof_fixed = static_cast<double>(in_contact.size()) - 2.0;
  const auto fixed = levenberg_marquardt(
      residuals(false), Eigen::Vector2d(w0_start, std::log(k_start)), Eigen::Vector2d(1e-3, 1.0));
  if (!fixed.has_covariance()) {
    return fail(std::string("pad_calibration: the quadratic pad fit failed (") +
                to_string(fixed.status) + ")");
  }
  PadFit fit;
  if (!fixed.converged()) {
    fit.warnings.push_back(
        std::string("pad_calibration: the quadratic pad fit did not converge (") +
        to_string(fixed.status) + "): k_pad and the contact width may be off");
  }
  auto fill = [&](const LmResult& r, bool free_n, double dof) {
    const double scale = std::max(1.0, r.cost / dof);
    const double k = std::exp(r.parameters(1));
    fit.pad.k = k;
    fit.pad.n = free_n ? r.parameters(2) : 2.0;
    fit.pad.model = free_n ? "power" : "quadratic";
    fit.pad.std = k * std::sqrt(r.covariance(1, 1) * scale);
    fit.pad.n_std =
        free_n ? std::optional<double>(std::sqrt(r.covariance(2, 2) * scale)) : std::nullopt;
    fit.contact_width = r.parameters(0);
    fit.contact_width_std = std::sqrt(r.covariance(0, 0) * scale);
    fit.chi2_per_dof = r.cost / dof;
  };
  fill(fixed, false, dof_fixed);
  fit.series = series_compliance(in_contact, options);
  if (in_contact.size() >= 5) {
    const auto free = levenberg_marquardt(
        residuals(true), Eigen::Vector3d(fixed.parameters(0), fixed.parameters(1), 2.0),
        Eigen::Vector3d(1e-3, 1.0, 1.0));
    // Only a converged free fit with a covariance can argue for n ≠ 2.
    if (free.converged() && free.has_covariance()) {
      const double dof = static_cast<double>(in_contact.size()) - 3.0;
      const double n_std = std::sqrt(free.covariance(2, 2) * std::max(1.0, free.cost / dof));
      if (std::abs(free.parameters(2) - 2.0) > options.exponent_significance * n_std) {
        fill(free, true, dof);
      }
    } else {
      fit.warnings.push_back(std::string("pad_calibration: the free-exponent pad fit failed (") +
                             to_string(free.status) + "): the quadratic pad is kept untested");
    }
  }
  return fit;
}

}  // namespace palpa::estimation
