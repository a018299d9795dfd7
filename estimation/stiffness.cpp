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
  // The pad model's own error moves every step's pad share the same way: a systematic error the
  // residuals cannot show. Propagated by refitting with k_pad (and a fitted n_pad) moved by a
  // small relative step; the two contributions are added as independent (their correlation is not
  // carried by the pad estimate, and treating them as independent errs on the wide side).
  StiffnessEstimate& e = fit->estimate;
  auto add = [&](const PadEstimate& moved, double step, double std) {
    const auto other = fit_palpa(steps, moved, options);
    if (!other || other->estimate.model != e.model) {
      fit->warnings.push_back(
          "stiffness: the pad model's spread could not be propagated (the refit with the pad "
          "moved changes the model): the std of k is too small");
      return;
    }
    const double dk = (*other->estimate.k - *e.k) / step * std;
    e.std = std::sqrt(*e.std * *e.std + dk * dk);
    if (e.n_std && other->estimate.n) {
      const double dn = (*other->estimate.n - *e.n) / step * std;
      e.n_std = std::sqrt(*e.n_std * *e.n_std + dn * dn);
    }
  };
  constexpr double kStep = 1e-3;
  const double pad_rel_std = pad.std ? *pad.std / pad.k : options.pad_rel_std;
  if (pad_rel_std > 0.0) {
    PadEstimate moved = pad;
    moved.k *= 1.0 + kStep;
    add(moved, kStep, pad_rel_std);
  }
  if (pad.n_std && *pad.n_std > 0.0) {
    PadEstimate moved = pad;
    moved.n += kStep;
    add(moved, kStep, *pad.n_std);
  }
  return fit;
}

}  // namespace palpa::estimation
