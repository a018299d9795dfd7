#include "estimation/recognition/features.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace palpa::recognition {
namespace {

Status check(const std::optional<Measured>& m, std::string_view name, bool positive) {
  if (!m) {
    return fail(std::string(name) + ": missing (the exploration did not measure it)");
  }
  if (!std::isfinite(m->value)) {
    return fail(std::string(name) + ": not finite");
  }
  if (positive && !(m->value > 0.0)) {
    return fail(std::string(name) + ": must be positive, is " + std::to_string(m->value));
  }
  // +∞ is an unknown spread (the estimate gave none): the feature is then unusable in the open-set
  // distance, never exact.
  if (std::isnan(m->std) || m->std < 0.0) {
    return fail(std::string(name) + ": spread must be >= 0 (+inf: unknown)");
  }
  return {};
}

}  // namespace

Result<ScaledFeatures> scale(const Features& f) {
  if (auto s = check(f.mass, "mass", true); !s) {
    return fail(s.error());
  }
  if (f.rigid && f.stiffness) {
    return fail("stiffness: a rigid object has none");
  }
  if (!f.rigid) {
    if (auto s = check(f.stiffness, "stiffness", true); !s) {
      return fail(s.error());
    }
  }
  if (auto s = check(f.mu_s, "mu_s", false); !s) {
    return fail(s.error());
  }
  if (auto s = check(f.mu_k, "mu_k", false); !s) {
    return fail(s.error());
  }
  ScaledFeatures out;
  out.value[kLogMass] = std::log(f.mass->value);
  out.std[kLogMass] = f.mass->std / f.mass->value;
  if (f.rigid) {
    out.value[kLogStiffness] = kRigidLogStiffness;
    out.std[kLogStiffness] = 0.0;
    out.value[kRigid] = 1.0;
  } else {
    out.value[kLogStiffness] = std::log(f.stiffness->value);
    out.std[kLogStiffness] = f.stiffness->std / f.stiffness->value;
    out.value[kRigid] = 0.0;
  }
  out.std[kRigid] = 0.0;
  out.value[kMuS] = f.mu_s->value;
  out.std[kMuS] = f.mu_s->std;
  out.value[kMuK] = f.mu_k->value;
  out.std[kMuK] = f.mu_k->std;
  return out;
}

Measured effective_stiffness(double k, double n, double k_std, double n_std,
                             std::optional<double> correlation) {
  // f = k dⁿ at f = F: d = (F/k)^(1/n), F/d = F^(1-1/n) k^(1/n).
  const double value = std::pow(kReferenceForce, 1.0 - 1.0 / n) * std::pow(k, 1.0 / n);
  const double a = (k_std / k) / n;                                  // from ln k
  const double b = std::log(kReferenceForce / k) / (n * n) * n_std;  // from n
  const double rho = correlation ? *correlation : (a * b > 0.0 ? 1.0 : -1.0);
  const double var = a * a + b * b + 2.0 * rho * a * b;
  return {value, value * std::sqrt(std::max(var, 0.0))};
}

}  // namespace palpa::recognition
