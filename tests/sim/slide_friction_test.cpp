// One finger's stick–slip model (physics.md §3.4).
#include <gtest/gtest.h>

#include <cmath>

#include "tools/sim/world/slide_friction.hpp"

namespace palpa::sim {
namespace {

TEST(SimSlideFriction, StickBreakAwaySlipPlateau) {
  const FrictionSpec mu{0.8, 0.6, 0.4};
  SlideFriction f(2500.0, mu);
  const double normal = 4.0;
  const double dt = 1e-3;
  const Eigen::Vector2d v(0.0, -0.003);
  double peak = 0.0;
  double previous = 0.0;
  bool broke = false;
  double stick_distance = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d force = f.step(v, normal, dt);
    // The object's friction on the finger opposes the finger's motion.
    EXPECT_GE(force.y(), 0.0);
    peak = std::max(peak, force.norm());
    if (!broke && f.slipping()) {
      broke = true;
      stick_distance = (i + 1) * v.norm() * dt;
      EXPECT_LE(previous, mu.mu_s * normal + 1e-12);
      EXPECT_GT(previous, mu.mu_s * normal - 2500.0 * v.norm() * dt);
    }
    previous = force.norm();
  }
  ASSERT_TRUE(broke);
  EXPECT_NEAR(peak, mu.mu_s * normal, 2500.0 * v.norm() * dt);
  EXPECT_NEAR(stick_distance, mu.mu_s * normal / 2500.0, 2 * v.norm() * dt);
  EXPECT_NEAR(f.force().norm(), mu.mu_k * normal + mu.sigma * v.norm(), 1e-12);
  // Stop: the pad stays sheared at the Coulomb level.
  for (int i = 0; i < 100; ++i) {
    f.step(Eigen::Vector2d::Zero(), normal, dt);
  }
  EXPECT_FALSE(f.slipping());
  EXPECT_NEAR(f.force().norm(), mu.mu_k * normal, 1e-12);
  EXPECT_NEAR(f.force().y(), mu.mu_k * normal, 1e-12);
}

TEST(SimSlideFriction, ReleaseRelaxesThePad) {
  SlideFriction f(2500.0, FrictionSpec{0.8, 0.6, 0.4});
  f.step(Eigen::Vector2d(0.001, 0.0), 4.0, 0.1);
  EXPECT_GT(f.force().norm(), 0.0);
  f.step(Eigen::Vector2d::Zero(), 0.0, 0.001);
  EXPECT_EQ(f.force().norm(), 0.0);
}

}  // namespace
}  // namespace palpa::sim
