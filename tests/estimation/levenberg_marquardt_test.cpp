// The Levenberg–Marquardt solver says how it ended: converged, at its step limit, stuck where no
// step helps, or singular (no covariance), on problems where the answer is known.
#include "estimation/levenberg_marquardt.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace palpa::estimation {
namespace {

using Residuals = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

// y = a·e^(b x) on 20 exact points, a = 2, b = −1.5.
Eigen::VectorXd exponential(const Eigen::VectorXd& th) {
  Eigen::VectorXd r(20);
  for (int i = 0; i < 20; ++i) {
    const double x = 0.1 * i;
    r(i) = 2.0 * std::exp(-1.5 * x) - th(0) * std::exp(th(1) * x);
  }
  return r;
}

TEST(LevenbergMarquardt, ConvergesWithACovariance) {
  const auto r =
      levenberg_marquardt(exponential, Eigen::Vector2d(1.0, -0.5), Eigen::Vector2d(1, 1));
  EXPECT_EQ(r.status, LmStatus::kConverged) << to_string(r.status);
  EXPECT_NEAR(r.parameters(0), 2.0, 1e-8);
  EXPECT_NEAR(r.parameters(1), -1.5, 1e-8);
  ASSERT_TRUE(r.has_covariance());
  EXPECT_GT(r.covariance(0, 0), 0.0);
  EXPECT_LT(r.condition_number, 100.0);
}

// Two parameters that enter only as their sum: the Jacobian's columns are equal. The cost reaches
// its minimum, but the parameters are not determined: no covariance, status singular.
TEST(LevenbergMarquardt, SingularJacobianGivesNoCovariance) {
  const Residuals sum = [](const Eigen::VectorXd& th) {
    Eigen::VectorXd r(5);
    for (int i = 0; i < 5; ++i) {
      r(i) = 3.0 * i - (th(0) + th(1)) * i;
    }
    return r;
  };
  const auto r = levenberg_marquardt(sum, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1, 1));
  EXPECT_EQ(r.status, LmStatus::kSingular) << to_string(r.status);
  EXPECT_FALSE(r.has_covariance());
  EXPECT_FALSE(r.converged());
  EXPECT_GT(r.condition_number, kLmMaxCondition);
}

TEST(LevenbergMarquardt, StepLimitIsNotConvergence) {
  const auto r =
      levenberg_marquardt(exponential, Eigen::Vector2d(1.0, -0.5), Eigen::Vector2d(1, 1), 1);
  EXPECT_EQ(r.status, LmStatus::kStepLimit) << to_string(r.status);
  EXPECT_FALSE(r.converged());
}

// A cost whose slope says "go up" while every step raises it (the residual jumps away from the
// start): not a minimum, and the solver must not call it one.
TEST(LevenbergMarquardt, NoImprovingStepIsNotConvergence) {
  const Residuals jump = [](const Eigen::VectorXd& th) {
    Eigen::VectorXd r(1);
    r(0) = th(0) - 1.0 + (std::abs(th(0)) > 1e-6 ? 2.0 : 0.0);
    return r;
  };
  const auto r = levenberg_marquardt(jump, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1));
  EXPECT_EQ(r.status, LmStatus::kNoImprovement) << to_string(r.status);
  EXPECT_FALSE(r.converged());
}

TEST(LevenbergMarquardt, StartOutsideTheDomain) {
  const Residuals none = [](const Eigen::VectorXd&) { return Eigen::VectorXd(); };
  const auto r = levenberg_marquardt(none, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1));
  EXPECT_EQ(r.status, LmStatus::kInvalidStart);
  EXPECT_FALSE(r.has_covariance());
}

}  // namespace
}  // namespace palpa::estimation
