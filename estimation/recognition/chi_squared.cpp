#include "estimation/recognition/chi_squared.hpp"

#include <cmath>

namespace palpa::recognition {
namespace {

// Regularised lower incomplete gamma P(a, x), series for x < a + 1, continued fraction otherwise
// (Press et al., Numerical Recipes §6.2).
double lower_gamma_p(double a, double x) {
  if (x <= 0.0) {
    return 0.0;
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
    return sum * std::exp(log_prefix);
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
  return 1.0 - std::exp(log_prefix) * h;
}

}  // namespace

double chi_squared_cdf(double x, int dof) {
  return lower_gamma_p(0.5 * dof, 0.5 * x);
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
