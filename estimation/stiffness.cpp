#include "estimation/stiffness.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "estimation/levenberg_marquardt.hpp"

namespace palpa::estimation {
namespace {

struct Point {
  double x;  // width + pad compression: the object's surfaces are at w0 − x apart of contact
  double force;
  double var;   // variance of force
  double dpad;  // d(pad compression)/df at this force
};

StiffnessEstimate rigid(std::optional<double> contact_width) {
  StiffnessEstimate e;
  e.model = StiffnessModel::kRigid;
  e.contact_width = contact_width;
  return e;
}

Result<StiffnessFit> fit_thesis(const std::vector<StepMean>& steps, const PadEstimate& pad,
                                std::optional<double> contact, const StiffnessOptions& options) {
  if (!contact) {
    return fail("squeeze: the grip force never exceeded the contact threshold");
  }
  double num = 0.0, den = 0.0;
  std::size_t n = 0;
  std::vector<std::pair<double, double>> pts;
  for (const auto& s : steps) {
    const double delta = *contact - s.width - pad_compression(pad, s.force);
    if (s.force <= options.min_force) {
      continue;
    }
    num += s.force * delta;
    den += delta * delta;
    pts.emplace_back(delta, s.force);
    ++n;
  }
  if (n < 2 || den <= 0.0) {
    return fail("squeeze: fewer than 2 steps beyond the contact width");
  }
  const double k = num / den;
  StiffnessFit fit;
  double rss = 0.0;
  for (const auto& [d, f] : pts) {
    rss += (f - k * d) * (f - k * d);
  }
  fit.rss_linear = rss;
  if (!(k > 0.0) || k > options.rigid_stiffness) {
    fit.estimate = rigid(*contact);
    return fit;
  }
  fit.estimate.model = StiffnessModel::kLinear;
  fit.estimate.k = k;
  fit.estimate.n = 1.0;
  fit.estimate.std = std::sqrt(rss / static_cast<double>(n - 1) / den);
  fit.estimate.contact_width = *contact;
  return fit;
}

// f = k (w0 − x): weighted LS in (k·w0, k) with effective variances var·(1 + k·dpad)².
struct LinearFit {
  double k = 0.0, w0 = 0.0, k_var = 0.0, w0_var = 0.0, rss = 0.0;
};

LinearFit fit_linear(const std::vector<Point>& pts) {
  LinearFit out;
  double k = 0.0;
  for (int iteration = 0; iteration < 4; ++iteration) {
    Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
    Eigen::Vector2d atb = Eigen::Vector2d::Zero();
    for (const auto& p : pts) {
      const double var = p.var * std::pow(1.0 + k * p.dpad, 2);
      const Eigen::Vector2d row(1.0, -p.x);
      ata += row * row.transpose() / var;
      atb += row * p.force / var;
    }
    const Eigen::Matrix2d cov = ata.inverse();
    const Eigen::Vector2d th = cov * atb;
    k = th(1);
    out.k = th(1);
    out.w0 = th(0) / th(1);
    out.k_var = cov(1, 1);
    // w0 = a/k: first-order propagation.
    Eigen::Vector2d jw(1.0 / th(1), -th(0) / (th(1) * th(1)));
    out.w0_var = jw.dot(cov * jw);
    out.rss = 0.0;
    for (const auto& p : pts) {
      const double var = p.var * std::pow(1.0 + std::max(0.0, k) * p.dpad, 2);
      out.rss += std::pow(p.force - k * (out.w0 - p.x), 2) / var;
    }
    if (!(k > 0.0)) {
      break;
    }
  }
  return out;
}

}  // namespace

double f_critical_one(double dof, double alpha) {
  // Two-sided normal quantile: erfc(z/√2) = alpha, by bisection.
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::numbers::sqrt2) > alpha ? lo : hi) = mid;
  }
  const double z = 0.5 * (lo + hi);
  const double z3 = z * z * z, z5 = z3 * z * z, z7 = z5 * z * z;
  const double t = z + (z3 + z) / (4.0 * dof) +
                   (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * dof * dof) +
                   (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * dof * dof * dof);
  return t * t;
}

std::optional<double> object_compression(const StiffnessEstimate& e, double force) {
  if (e.model == StiffnessModel::kRigid || !e.k || !e.n || *e.k <= 0.0) {
    return std::nullopt;
  }
  return std::pow(force / *e.k, 1.0 / *e.n);
}

std::optional<double> secant_stiffness(const StiffnessEstimate& e, double force) {
  const auto delta = object_compression(e, force);
  if (!delta) {
    return std::nullopt;
  }
  return force / *delta;
}

namespace {

Result<StiffnessFit> fit_palpa(const std::vector<StepMean>& steps, const PadEstimate& pad,
                               const StiffnessOptions& options) {
  std::vector<Point> pts;
  double f_max = 0.0;
  for (const auto& s : steps) {
    if (s.force <= options.min_force) {
      continue;
    }
    const double dp = pad_compression(pad, s.force);
    pts.push_back({s.width + dp, s.force, s.force_var, dp / (pad.n * s.force)});
    f_max = std::max(f_max, s.force);
  }
  if (pts.size() < 3) {
    return fail("squeeze: fewer than 3 steps in contact");
  }
  const LinearFit lin = fit_linear(pts);
  const double dof_lin = static_cast<double>(pts.size()) - 2.0;
  StiffnessFit fit;
  fit.rss_linear = lin.rss;
  if (!(lin.k > 0.0) || lin.k > options.rigid_stiffness) {
    fit.estimate = rigid(lin.w0);
    return fit;
  }
  const double lin_scale = std::max(1.0, lin.rss / dof_lin);
  fit.estimate.model = StiffnessModel::kLinear;
  fit.estimate.k = lin.k;
  fit.estimate.n = 1.0;
  fit.estimate.std = std::sqrt(lin.k_var * lin_scale);
  fit.estimate.contact_width = lin.w0;

  if (pts.size() < 5) {
    return fit;
  }
  // Power law, θ = (w0, ln k, n); weights from the previous solution's slope (effective variance).
  Eigen::VectorXd best;
  LmResult best_result;
  double best_cost = std::numeric_limits<double>::infinity();
  // Starts: the linear fit's contact point, or just beyond the widest step where the linear fit
  // puts contact inside the data (a stiffening object); three exponents.
  double x_widest = -std::numeric_limits<double>::infinity();
  double x_narrowest = std::numeric_limits<double>::infinity();
  for (const auto& p : pts) {
    x_widest = std::max(x_widest, p.x);
    x_narrowest = std::min(x_narrowest, p.x);
  }
  std::vector<LmStatus> failures;
  std::vector<std::pair<double, double>> starts;
  for (double w0 : {lin.w0, x_widest + 5e-6, x_widest + 30e-6, x_widest + 100e-6}) {
    if (!(w0 > x_widest)) {
      continue;
    }
    for (double n0 : {1.0, 1.5, 2.0}) {
      starts.emplace_back(w0, n0);
    }
  }
  for (const auto& [w0_start, n0] : starts) {
    Eigen::VectorXd th(3);
    th << w0_start, std::log(f_max / std::pow(w0_start - x_narrowest, n0)), n0;
    LmResult r;
    for (int outer = 0; outer < 3; ++outer) {
      std::vector<double> var(pts.size());
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const double d = std::max(th(0) - pts[i].x, 1e-9);
        const double slope = std::exp(th(1)) * th(2) * std::pow(d, th(2) - 1.0);
        var[i] = pts[i].var * std::pow(1.0 + slope * pts[i].dpad, 2);
      }
      auto residuals = [&](const Eigen::VectorXd& p) -> Eigen::VectorXd {
        Eigen::VectorXd res(static_cast<Eigen::Index>(pts.size()));
        if (p(2) <= 0.2 || p(2) > 5.0) {
          return Eigen::VectorXd();
        }
        const double k = std::exp(p(1));
        for (std::size_t i = 0; i < pts.size(); ++i) {
          const double d = p(0) - pts[i].x;
          if (d <= 0.0) {
            return Eigen::VectorXd();
          }
          res(static_cast<Eigen::Index>(i)) =
              (pts[i].force - k * std::pow(d, p(2))) / std::sqrt(var[i]);
        }
        return res;
      };
      r = levenberg_marquardt(residuals, th, Eigen::Vector3d(1e-4, 1.0, 1.0));
      th = r.parameters;
    }
    // Only a converged fit with a covariance competes; a start that ends elsewhere is a start
    // that failed, reported only where every start fails.
    if (r.converged() && r.has_covariance() && r.cost < best_cost) {
      best_cost = r.cost;
      best = th;
      best_result = r;
    } else if (!r.converged() || !r.has_covariance()) {
      failures.push_back(r.status);
    }
  }
  if (best.size() == 0) {
    if (!failures.empty()) {
      fit.warnings.push_back(std::string("stiffness: the power-law fit failed from every start (") +
                             to_string(failures.front()) + "): the linear model is kept untested");
    }
    return fit;
  }
  fit.rss_power = best_cost;
  const double dof_pow = static_cast<double>(pts.size()) - 3.0;
  const double f_stat = (lin.rss - best_cost) / std::max(best_cost / dof_pow, 1e-300);
  if (f_stat > f_critical_one(dof_pow, options.power_false_alarm)) {
    const double scale = std::max(1.0, best_cost / dof_pow);
    StiffnessEstimate e;
    e.model = StiffnessModel::kPower;
    e.k = std::exp(best(1));
    e.n = best(2);
    e.std = *e.k * std::sqrt(best_result.covariance(1, 1) * scale);
    e.n_std = std::sqrt(best_result.covariance(2, 2) * scale);
    e.k_n_correlation = best_result.covariance(1, 2) /
                        std::sqrt(best_result.covariance(1, 1) * best_result.covariance(2, 2));
    e.contact_width = best(0);
    if (const auto secant = secant_stiffness(e, f_max);
        secant && *secant > options.rigid_stiffness) {
      fit.estimate = rigid(best(0));
    } else {
      fit.estimate = e;
    }
  }
  return fit;
}

}  // namespace

std::vector<StepMean> elastic_step_forces(const std::vector<StepMean>& steps, double contact_width,
                                          const StiffnessOptions& options) {
  std::vector<StepMean> out = steps;
  const bool timed = std::any_of(steps.begin(), steps.end(),
                                 [](const StepMean& s) { return s.window_end != 0.0; });
  const bool creep = timed && options.contact_creep > 0.0 && options.creep_time > 0.0;
  const double tau = options.creep_time;
  double relaxed = 0.0;  // N, the relaxed part of the force when the current step begins
  for (std::size_t i = 0; i < out.size(); ++i) {
    StepMean& s = out[i];
    const double closure = contact_width - s.width;
    if (!(s.force > options.min_force) || !(closure > 0.0)) {
      relaxed = 0.0;  // out of contact the contact recovers
      continue;
    }
    // Standard linear solid from the step's start: r(t) = c·f + (r₀ − c·f)·e^(−t/τ), averaged
    // over the step's window [a, b] (the measured f stands for the elastic one: an error of c²).
    double mean_relaxed = 0.0;
    if (creep) {
      const double target = options.contact_creep * s.force;
      const double a = s.window_begin - s.step_begin;
      const double b = s.window_end - s.step_begin;
      const double mean_decay =
          b > a ? tau / (b - a) * (std::exp(-a / tau) - std::exp(-b / tau)) : std::exp(-a / tau);
      mean_relaxed = target + (relaxed - target) * mean_decay;
      const double next = i + 1 < out.size() ? out[i + 1].step_begin : s.window_end;
      relaxed = target + (relaxed - target) * std::exp(-(next - s.step_begin) / tau);
    }
    // Dahl: the loading branch is reached within hysteresis_width of closing from contact.
    const double branch =
        options.hysteresis_width > 0.0 ? 1.0 - std::exp(-closure / options.hysteresis_width) : 1.0;
    s.force = (s.force + mean_relaxed) / (1.0 + options.contact_hysteresis * branch);
  }
  return out;
}

Result<StiffnessFit> fit_stiffness(const std::vector<StepMean>& steps, const PadEstimate& pad,
                                   Method method, std::optional<double> thesis_contact_width,
                                   const StiffnessOptions& options) {
  if (method == Method::kThesis) {
    return fit_thesis(steps, pad, thesis_contact_width, options);
  }
  auto fit = fit_palpa(steps, pad, options);
  if (!fit || fit->estimate.model == StiffnessModel::kRigid) {
    return fit;
  }
  // (ln k, n) of `to` minus those of `from`, two fits of one model.
  auto difference = [](const StiffnessEstimate& to, const StiffnessEstimate& from) {
    Eigen::Vector2d d(std::log(*to.k / *from.k), 0.0);
    if (to.model == StiffnessModel::kPower) {
      d(1) = *to.n - *from.n;
    }
    return d;
  };
  // The contact's hysteresis and creep taken out at their configured sizes (the fit is repeated
  // on the elastic step forces); what they moved, at contact_size_spread, joins the spread below.
  std::vector<StepMean> elastic = steps;
  Eigen::Vector2d contact_shift = Eigen::Vector2d::Zero();
  if (options.contact_hysteresis > 0.0 || options.contact_creep > 0.0) {
    auto moved = elastic_step_forces(steps, *fit->estimate.contact_width, options);
    auto corrected = fit_palpa(moved, pad, options);
    if (corrected && corrected->estimate.model == fit->estimate.model) {
      contact_shift = difference(corrected->estimate, fit->estimate);
      elastic = std::move(moved);
      fit = std::move(corrected);
    } else {
      fit->warnings.push_back(
          "stiffness: the contact's hysteresis and creep could not be taken out (the refit "
          "without them changes the model): k and n carry them");
    }
  }
  // Systematic errors the residuals cannot show join the fit's covariance of (ln k, n) as the
  // shift they cause (so the correlation the secant stiffness needs carries them too): the pad
  // model's own error, which moves every step's pad share the same way, propagated by refitting
  // with k_pad (and a fitted n_pad) moved by a small step and scaled to its std, the two added as
  // independent (the pad estimate does not carry their correlation, and treating them as
  // independent errs on the wide side); and the error of the contact's correction.
  StiffnessEstimate& e = fit->estimate;
  const bool power = e.model == StiffnessModel::kPower;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  cov(0, 0) = std::pow(*e.std / *e.k, 2);
  if (power) {
    cov(1, 1) = std::pow(*e.n_std, 2);
    cov(0, 1) = cov(1, 0) = *e.k_n_correlation * std::sqrt(cov(0, 0) * cov(1, 1));
  }
  // A size known within ±spread, uniformly: the variance of its share of the shift is spread²/3.
  cov += std::pow(options.contact_size_spread, 2) / 3.0 * contact_shift * contact_shift.transpose();
  auto propagate_pad = [&](const PadEstimate& moved, double scale) {
    const auto other = fit_palpa(elastic, moved, options);
    if (!other || other->estimate.model != e.model) {
      fit->warnings.push_back(
          "stiffness: the pad model's spread could not be propagated (the refit with the pad "
          "moved changes the model): the std of k is too small");
      return;
    }
    const Eigen::Vector2d d = difference(other->estimate, e) * scale;
    cov += d * d.transpose();
  };
  constexpr double kStep = 1e-3;
  const double pad_rel_std = pad.std ? *pad.std / pad.k : options.pad_rel_std;
  if (pad_rel_std > 0.0) {
    PadEstimate moved = pad;
    moved.k *= 1.0 + kStep;
    propagate_pad(moved, pad_rel_std / kStep);
  }
  if (pad.n_std && *pad.n_std > 0.0) {
    PadEstimate moved = pad;
    moved.n += kStep;
    propagate_pad(moved, *pad.n_std / kStep);
  }
  e.std = *e.k * std::sqrt(cov(0, 0));
  if (power) {
    e.n_std = std::sqrt(cov(1, 1));
    e.k_n_correlation = cov(0, 1) / std::sqrt(cov(0, 0) * cov(1, 1));
  }
  return fit;
}

}  // namespace palpa::estimation
