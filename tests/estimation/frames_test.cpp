// Sign conventions on cases with an obvious answer (physics.md §1).
#include "estimation/frames.hpp"

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "estimation/mass_com.hpp"

namespace palpa::estimation {
namespace {

// What both sensors read when an object of mass m with COM r (grasp frame) hangs in the grasp under
// gravity g_g, shared evenly, with grip force `grip`.
std::pair<Wrench, Wrench> readings(double m, const Eigen::Vector3d& r, const Eigen::Vector3d& g,
                                   double grip, double d_f) {
  // The pair must carry F = m g and τ = r × m g. Give each finger half the force; put the moment on
  // finger 1 in grasp coordinates after removing the force moments p × f.
  const Eigen::Vector3d f_half = 0.5 * m * g;
  const Eigen::Vector3d p1(0, 0, -d_f / 2), p2(0, 0, d_f / 2);
  const Eigen::Vector3d tau = r.cross(m * g) - p1.cross(f_half) - p2.cross(f_half);
  const Eigen::Matrix3d r2 = sensor_to_grasp_rotation(2);
  Wrench w1, w2;
  w1.head<3>() = f_half + Eigen::Vector3d(0, 0, -grip);
  w1.tail<3>() = tau;
  // Finger 2 in its own frame: grasp = R2 · sensor, R2 = R2ᵀ.
  w2.head<3>() = r2.transpose() * (f_half + Eigen::Vector3d(0, 0, grip));
  w2.tail<3>() = Eigen::Vector3d::Zero();
  return {w1, w2};
}

TEST(EstimationFrames, GripForcesCancelAndBothSensorsReadNegativeFz) {
  const auto [w1, w2] =
      readings(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, -9.81, 0), 5.0, 0.06);
  EXPECT_LT(w1(2), 0.0);
  EXPECT_LT(w2(2), 0.0);
  EXPECT_NEAR(grasp_wrench(w1, w2, 0.06).norm(), 0.0, 1e-12);
}

TEST(EstimationFrames, GravityPointsDownInTheGraspFrame) {
  // Grasp frame = base frame: gravity is −z.
  EXPECT_TRUE(gravity_in_grasp(Eigen::Matrix3d::Identity()).isApprox(Eigen::Vector3d(0, 0, -9.81)));
  // The traces' start pose: gravity along −y of the grasp frame.
  Eigen::Matrix3d r;
  r << 0, 0, -1, -1, 0, 0, 0, 1, 0;
  EXPECT_TRUE(gravity_in_grasp(r).isApprox(Eigen::Vector3d(0, -9.81, 0)));
}

TEST(EstimationFrames, HeavierThanZeroAndComOnTheSideItWasPlaced) {
  const double m = 0.3;
  const Eigen::Vector3d com(0.01, -0.004, 0.006);
  std::vector<PoseMean> poses;
  for (const Eigen::Vector3d& g :
       {Eigen::Vector3d(0, -9.81, 0), Eigen::Vector3d(6.9, -6.9, 0), Eigen::Vector3d(-6.9, -6.9, 0),
        Eigen::Vector3d(0, -6.9, 6.9), Eigen::Vector3d(0, -6.9, -6.9)}) {
    const auto [w1, w2] = readings(m, com, g, 8.0, 0.06);
    PoseMean p;
    p.gravity = g;
    p.wrench = grasp_wrench(w1, w2, 0.06);
    p.variance = Wrench::Constant(1e-6);
    poses.push_back(p);
  }
  for (Method method : {Method::kPalpa, Method::kThesis}) {
    auto fit = fit_mass_com(poses, method);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_NEAR(fit->mass, m, 1e-9);
    EXPECT_GT(fit->com.x(), 0.0);
    EXPECT_LT(fit->com.y(), 0.0);
    EXPECT_GT(fit->com.z(), 0.0);
    EXPECT_TRUE(fit->com.isApprox(com, 1e-9)) << fit->com.transpose();
  }
}

TEST(EstimationFrames, CrosstalkCorrectionRemovesTheShareOfFz) {
  SensorCorrection c;
  c.offset[0] << 0.1, 0.2, 0.3, 0, 0, 0;
  c.crosstalk[0] = Eigen::Vector2d(0.02, -0.03);
  Wrench raw;
  raw << 0.1 + 0.02 * -5.0, 0.2 - 0.03 * -5.0, 0.3 - 5.0, 0, 0, 0;
  const Wrench w = c.apply(raw, 1);
  EXPECT_NEAR(w(0), 0.0, 1e-12);
  EXPECT_NEAR(w(1), 0.0, 1e-12);
  EXPECT_NEAR(w(2), -5.0, 1e-12);
}

}  // namespace
}  // namespace palpa::estimation
