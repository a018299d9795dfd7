// The χ² distribution the open-set bound comes from: a squared distance in units of the class
// spread, summed over `dof` independent features, is χ²(dof) distributed for a member of the class;
// and Student's t, for a spread estimated from few trials (each feature's term is taken to the
// normal equivalent first).
#pragma once

namespace palpa::recognition {

// P(X ≤ x) for X ~ χ²(dof); dof ≥ 1.
double chi_squared_cdf(double x, int dof);

// The x with chi_squared_cdf(x, dof) = p, for 0 < p < 1 (relative accuracy ~1e-12).
double chi_squared_quantile(double p, int dof);

// P(X > x), accurate also where it is tiny.
double chi_squared_upper_tail(double x, int dof);

// P(|T| > |t|) for T ~ Student's t with nu > 0 degrees of freedom.
double student_t_two_sided_tail(double t, double nu);

// The z² of a standard normal as far out as t is for t(nu): P(|Z| > |z|) = P(|T| > |t|). A sum of
// these over independent features is χ²(features) distributed, whatever each feature's nu;
// t² for nu ≥ 1e6.
double normal_equivalent_square(double t, double nu);

}  // namespace palpa::recognition
