#include "estimation/recognition/chi_squared.hpp"

#include <cmath>

namespace palpa::recognition {
namespace {

// Regularised incomplete gamma: P(a, x) (lower) where `upper` is false, else Q(a, x) = 1 − P,
// each from the expansion that is accurate for it: series for x < a + 1, continued fraction
// otherwise (Press et al., Numerical Recipes §6.2). Q from the fraction keeps tiny tails exact.
double incomplete_gamma(double a, double x, bool upper) {
  if (x <= 0.0) {
    return upper ? 1.0 : 0.0;
  }
  // lgamma_r, not std::lgamma: lgamma writes the sign to the global signgam, a race between the
  // threads that recognise (a > 0 here, so the sign is +1 and not needed).
  int sign = 0;
  const double log_prefix = a * std::log(x) - x - lgamma_r(a, &sign);
  if (x < a + 1.0) {
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) {
        break;
      }
    }
    const double p = sum * std::exp(log_prefix);
    return upper ? 1.0 - p : p;
  }
  // Modified Lentz for Q(a, x).
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) {
      d = kTiny;
    }
    c = b + an / c;
    if (std::abs(c) < kTiny) {
      c = kTiny;
    }
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) {
      break;
    }
  }
  const double q = std::exp(log_prefix) * h;
  return upper ? q : 1.0 - q;
}

// Regularised incomplete beta I_x(a, b) by its continued fraction (Numerical Recipes §6.4).
double incomplete_beta(double a, double b, double x) {
  if (x <= 0.0) {
    return 0.0;
  }
  if (x >= 1.0) {
    return 1.0;
  }
  int sign = 0;
  const double log_front = lgamma_r(a + b, &sign) - lgamma_r(a, &sign) - lgamma_r(b, &sign) +
                           a * std::log(x) + b * std::log1p(-x);
  if (x > (a + 1.0) / (a + b + 2.0)) {
    return 1.0 - incomplete_beta(b, a, 1.0 - x);
  }
  constexpr double kTiny = 1e-300;
  double c = 1.0;
  double d = 1.0 - (a + b) * x / (a + 1.0);
  d = 1.0 / (std::abs(d) < kTiny ? kTiny : d);
  double h = d;
  for (int m = 1; m < 1000; ++m) {
    const double md = m;
    for (int half = 0; half < 2; ++half) {
      const double num = half == 0
                             ? md * (b - md) * x / ((a + 2 * md - 1) * (a + 2 * md))
                             : -(a + md) * (a + b + md) * x / ((a + 2 * md) * (a + 2 * md + 1));
      d = 1.0 + num * d;
      d = 1.0 / (std::abs(d) < kTiny ? kTiny : d);
      c = 1.0 + num / c;
      c = std::abs(c) < kTiny ? kTiny : c;
      h *= d * c;
    }
    if (std::abs(d * c - 1.0) < 1e-15) {
      break;
    }
  }
  return std::exp(log_front) * h / a;
}

}  // namespace

double chi_squared_cdf(double x, int dof) {
  return incomplete_gamma(0.5 * dof, 0.5 * x, false);
}

double chi_squared_upper_tail(double x, int dof) {
  return incomplete_gamma(0.5 * dof, 0.5 * x, true);
}

double student_t_two_sided_tail(double t, double nu) {
  return incomplete_beta(0.5 * nu, 0.5, nu / (nu + t * t));
}

double normal_equivalent_square(double t, double nu) {
  if (!(nu < 1e6)) {
    return t * t;
  }
  const double tail = student_t_two_sided_tail(t, nu);
  if (!(tail < 1.0)) {
    return 0.0;
  }
  // z² with P(χ²(1) > z²) = tail, by bisection on the log of the tail (tails to 1e-300).
  double lo = 0.0, hi = std::max(t * t, 1.0);
  while (chi_squared_upper_tail(hi, 1) > tail && hi < 1e5) {
    hi *= 2.0;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi_squared_upper_tail(mid, 1) > tail ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double chi_squared_quantile(double p, int dof) {
  double lo = 0.0;
  double hi = static_cast<double>(dof) + 10.0;
  while (chi_squared_cdf(hi, dof) < p && hi < 1e6) {
    hi *= 2.0;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi_squared_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace palpa::recognition
