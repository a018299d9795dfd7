// The χ² distribution the open-set bound comes from: a squared distance in units of the class
// spread, summed over `dof` independent features, is χ²(dof) distributed for a member of the class.
#pragma once

namespace palpa::recognition {

// P(X ≤ x) for X ~ χ²(dof); dof ≥ 1.
double chi_squared_cdf(double x, int dof);

// The x with chi_squared_cdf(x, dof) = p, for 0 < p < 1 (relative accuracy ~1e-12).
double chi_squared_quantile(double p, int dof);

}  // namespace palpa::recognition
