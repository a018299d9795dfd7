#include "estimation/pose_planner.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "estimation/frames.hpp"
#include "estimation/mass_com.hpp"
#include "estimation/pose_set.hpp"
#include "estimation/trace.hpp"

namespace palpa::estimation {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Start {
  JointVector q0;
  Eigen::Matrix3d r_f_g;
};

// The simulator's and the traces' start pose: grasp line horizontal, gravity along −y of the grasp
// frame.
Start trace_start() {
  Start s;
  s.q0 << 0, 0.6, 0, -1.2, 0, 1.34159, 0;
  s.r_f_g << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return s;
}

Eigen::Vector3d grasp_point(const JointVector& q, const Eigen::Vector3d& offset) {
  const Pose p = flange_pose(q);
  return p.position + p.rotation * offset;
}

// What every plan must satisfy, whatever the start and the options.
void expect_valid_plan(const PosePlan& plan, const Start& s, const PosePlannerOptions& o) {
  const Eigen::Vector3d start_point = grasp_point(s.q0, o.grasp_offset);
  for (const auto& p : plan.poses) {
    // The joint targets reach the planned orientation (FK), inside the limits minus the margin.
    EXPECT_TRUE(within_joint_limits(p.q, o.joint_margin - 1e-9)) << p.q.transpose();
    const Eigen::Matrix3d reached = grasp_rotation(p.q, s.r_f_g);
    EXPECT_LT(Eigen::AngleAxisd(reached * p.rotation_base_grasp.transpose()).angle(), 1e-7);
    EXPECT_TRUE(gravity_in_grasp(reached).isApprox(p.gravity, 1e-6));
    // The planned tilt is what the pose is: the start orientation turned by `tilt` about `axis`.
    const Eigen::Matrix3d r0 = grasp_rotation(s.q0, s.r_f_g);
    const Eigen::Matrix3d expected =
        p.axis.isZero() ? r0 : Eigen::Matrix3d(r0 * Eigen::AngleAxisd(p.tilt, p.axis));
    EXPECT_TRUE(reached.isApprox(expected, 1e-6));
    // The arm tilts in place and the object does not pivot.
    EXPECT_LE((grasp_point(p.q, o.grasp_offset) - start_point).norm(), o.position_tolerance + 1e-9);
    EXPECT_LE(p.grasp_moment_bound, o.max_grasp_moment + 1e-12);
    EXPECT_LE(std::abs(p.tilt), o.tilt + 1e-12);
  }
  EXPECT_TRUE(std::isfinite(plan.expected_condition_number));
}

// Noisy wrench samples at the planned poses, as the sensors would give them.
std::vector<PoseSample> synthetic_rotate(const PosePlan& plan, double m, const Eigen::Vector3d& com,
                                         double noise_f, double noise_t, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nf(0.0, noise_f), nt(0.0, noise_t);
  const Eigen::Vector3d bias_f(0.12, -0.3, 0.07), bias_t(0.003, -0.002, 0.001);
  std::vector<PoseSample> samples;
  for (std::size_t i = 0; i < plan.poses.size(); ++i) {
    const Eigen::Vector3d& g = plan.poses[i].gravity;
    for (int k = 0; k < 100; ++k) {
      PoseSample s;
      s.pose = static_cast<int>(i);
      s.gravity = g;
      s.wrench.head<3>() = m * g + bias_f + Eigen::Vector3d(nf(rng), nf(rng), nf(rng));
      s.wrench.tail<3>() = com.cross(m * g) + bias_t + Eigen::Vector3d(nt(rng), nt(rng), nt(rng));
      samples.push_back(s);
    }
  }
  return samples;
}

TEST(EstimationPosePlanner, TraceStartGivesABalancedCrossReducedToTheJointLimits) {
  const Start s = trace_start();
  const PosePlannerOptions o;
  auto plan = plan_rotate_poses(s.q0, s.r_f_g, o);
  ASSERT_TRUE(plan) << plan.error().message;
  ASSERT_EQ(plan->poses.size(), 5u);
  expect_valid_plan(*plan, s, o);
  EXPECT_TRUE(plan->poses[0].q.isApprox(s.q0));
  // From this start joint 6 leaves no room for ±40° about grasp x (the pitch): that tilt is
  // reduced, with a warning, while the tilt about the grasp line keeps the full 40°.
  bool x_reduced = false;
  for (const auto& p : plan->poses) {
    if (std::abs(p.axis.x()) > 0.99) {
      EXPECT_LT(std::abs(p.tilt), o.tilt - 1e-9);
      EXPECT_GE(std::abs(p.tilt), 20.0 * kDeg);
      x_reduced = true;
    }
    if (std::abs(p.axis.z()) > 0.99) {
      EXPECT_NEAR(std::abs(p.tilt), o.tilt, 1e-12);
    }
  }
  EXPECT_TRUE(x_reduced);
  ASSERT_EQ(plan->warnings.size(), 1u);
  EXPECT_NE(plan->warnings[0].find("joint limits"), std::string::npos) << plan->warnings[0];
  // Balanced: each axis is tilted by the same angle both ways, so gravity averages out across the
  // start gravity (q0's gravity is along −y to 3·10⁻⁶ rad only, hence the projection).
  Eigen::Vector3d g_sum = Eigen::Vector3d::Zero();
  for (const auto& p : plan->poses) {
    g_sum += p.gravity;
  }
  const Eigen::Vector3d g0 = plan->poses[0].gravity.normalized();
  EXPECT_LT((g_sum - g_sum.dot(g0) * g0).norm(), 1e-6);
  EXPECT_LT(std::abs(g0.y() + 1.0), 1e-9);
  EXPECT_LT(plan->expected_condition_number, 20.0);
  // The thesis set (0..10° about one axis) is far worse conditioned.
  Eigen::MatrixXd a(30, 10);
  for (int i = 0; i < 5; ++i) {
    const double th = 2.5 * i * kDeg;
    Eigen::Matrix<double, 6, 10> rows =
        mass_com_design(Eigen::Vector3d(0, -9.81 * std::cos(th), 9.81 * std::sin(th)));
    rows.topRows<3>() /= o.noise_force;
    rows.bottomRows<3>() /= o.noise_moment;
    a.middleRows(Eigen::Index{6} * i, 6) = rows;
  }
  EXPECT_GT(column_scaled_condition(a), 10 * plan->expected_condition_number);
}

TEST(EstimationPosePlanner, MassAndComAreRecoveredAtThePlannedPoses) {
  const Start s = trace_start();
  auto plan = plan_rotate_poses(s.q0, s.r_f_g);
  ASSERT_TRUE(plan) << plan.error().message;
  const double m = 0.31;
  const Eigen::Vector3d com(0.004, -0.006, 0.012);
  // Noise-free: exact up to rounding, with the bias wrench separated from the object.
  {
    auto fit =
        fit_mass_com(average_poses(synthetic_rotate(*plan, m, com, 0.0, 0.0, 1)), Method::kPalpa);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_NEAR(fit->mass, m, 1e-9);
    EXPECT_LT((fit->com - com).norm(), 1e-9);
  }
  // Noisy (the sensors' level): within a few reported stds, every COM component observable.
  for (std::uint64_t seed = 2; seed < 6; ++seed) {
    auto fit = fit_mass_com(average_poses(synthetic_rotate(*plan, m, com, 0.05, 1e-3, seed)),
                            Method::kPalpa);
    ASSERT_TRUE(fit) << fit.error().message;
    EXPECT_NEAR(fit->mass, m, 4.0 * fit->mass_std);
    EXPECT_LT(fit->mass_std, 0.01 * m);
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(fit->observable[static_cast<std::size_t>(i)]);
      EXPECT_NEAR(fit->com(i), com(i), 4.0 * fit->com_std(i));
      EXPECT_LT(fit->com_std(i), 1e-3);
    }
  }
}

TEST(EstimationPosePlanner, TiltAboutTheGraspLineIsReducedForAHeavyObject) {
  const Start s = trace_start();
  PosePlannerOptions o;
  o.mass_guess = 1.0;
  o.com_radius_guess = 0.02;  // 0.196 N·m at 90°: a 40° tilt about z would need 0.126 N·m
  auto plan = plan_rotate_poses(s.q0, s.r_f_g, o);
  ASSERT_TRUE(plan) << plan.error().message;
  expect_valid_plan(*plan, s, o);
  bool reduced = false;
  for (const auto& p : plan->poses) {
    if (std::abs(p.axis.z()) > 0.9) {
      // sin θ ≤ 0.04 / 0.196: θ ≤ 11.8°, in steps of 2.5° from 40°: 10°.
      EXPECT_NEAR(std::abs(p.tilt), 10.0 * kDeg, 1e-9);
      reduced = true;
    }
  }
  EXPECT_TRUE(reduced);
  bool moment_warning = false;
  for (const auto& w : plan->warnings) {
    moment_warning |= w.find("moment") != std::string::npos;
  }
  EXPECT_TRUE(moment_warning);
}

TEST(EstimationPosePlanner, DiagonalsAddFourPoses) {
  const Start s = trace_start();
  PosePlannerOptions o;
  o.diagonals = true;
  auto plan = plan_rotate_poses(s.q0, s.r_f_g, o);
  ASSERT_TRUE(plan) << plan.error().message;
  EXPECT_EQ(plan->poses.size(), 9u);
  expect_valid_plan(*plan, s, o);
}

// The thesis's arc (pose_set = kThesis): 0, 2.5, 5, 7.5, 10° about grasp x, nothing reduced or
// dropped, the one-sided arc pose_set_of calls the thesis's, and as ill-conditioned as
// physics.md §3.1 says (> 10³).
TEST(EstimationPosePlanner, ThesisPoseSetIsTheThesisArcAboutGraspX) {
  const Start s = trace_start();
  PosePlannerOptions o;
  o.pose_set = PoseSet::kThesis;
  auto plan = plan_rotate_poses(s.q0, s.r_f_g, o);
  ASSERT_TRUE(plan) << plan.error().message;
  ASSERT_EQ(plan->poses.size(), kThesisTiltsDeg.size());
  EXPECT_TRUE(plan->warnings.empty());
  expect_valid_plan(*plan, s, o);
  Trace trace;
  for (std::size_t i = 0; i < plan->poses.size(); ++i) {
    const auto& p = plan->poses[i];
    EXPECT_NEAR(p.tilt / kDeg, kThesisTiltsDeg[i], 1e-12) << i;
    if (i > 0) {
      EXPECT_TRUE(p.axis.isApprox(Eigen::Vector3d::UnitX(), 1e-12)) << p.axis.transpose();
    }
    EXPECT_NEAR(p.grasp_moment_bound, 0.0, 1e-12);
    Sample sample;
    sample.t = static_cast<double>(i);
    sample.phase = Phase::kRotate;
    sample.step = static_cast<int>(i);
    sample.rotation = grasp_rotation(p.q, s.r_f_g);
    trace.samples.push_back(sample);
  }
  EXPECT_EQ(pose_set_of(trace), PoseSet::kThesis);
  EXPECT_GT(plan->expected_condition_number, 1e3);
}

TEST(EstimationPosePlanner, RejectsAStartOutsideTheLimits) {
  Start s = trace_start();
  s.q0(3) = -2.2;  // beyond −120°
  EXPECT_FALSE(plan_rotate_poses(s.q0, s.r_f_g));
}

TEST(EstimationPosePlanner, RejectsGravityAlongTheGraspLine) {
  Start s = trace_start();
  s.r_f_g = Eigen::Matrix3d::Identity();  // grasp z = flange z, pointing down
  EXPECT_FALSE(plan_rotate_poses(s.q0, s.r_f_g));
}

TEST(EstimationInverseKinematics, ReachesARotationAndHoldsThePoint) {
  const Start s = trace_start();
  const Pose start = flange_pose(s.q0);
  IkOptions o;
  o.point_in_flange = Eigen::Vector3d(0, 0, 0.15);
  const Eigen::Vector3d point = start.position + start.rotation * o.point_in_flange;
  const Eigen::Matrix3d target =
      start.rotation * Eigen::AngleAxisd(25.0 * kDeg, Eigen::Vector3d(1, 1, 0).normalized());
  auto q = solve_ik(target, point, s.q0, o);
  ASSERT_TRUE(q);
  const Pose reached = flange_pose(*q);
  EXPECT_LT(Eigen::AngleAxisd(target * reached.rotation.transpose()).angle(), 1e-8);
  EXPECT_LT((reached.position + reached.rotation * o.point_in_flange - point).norm(), 1e-6);
  EXPECT_TRUE(within_joint_limits(*q, o.joint_margin - 1e-9));
}

TEST(EstimationInverseKinematics, FailsOutOfReachAndBeyondTheLimits) {
  const Start s = trace_start();
  const Pose start = flange_pose(s.q0);
  // 2 m from the base: beyond the arm's reach.
  EXPECT_FALSE(solve_ik(start.rotation, Eigen::Vector3d(2.0, 0, 0.4), s.q0, 5.0 * kDeg));
  // Pitching the flange by 80° about the pitch axis in place needs joint 6 beyond its limit.
  IkOptions o;
  o.point_in_flange = Eigen::Vector3d(0, 0, 0.15);
  const Eigen::Vector3d point = start.position + start.rotation * o.point_in_flange;
  const Eigen::Matrix3d pitched =
      start.rotation * Eigen::AngleAxisd(-80.0 * kDeg, Eigen::Vector3d::UnitY());
  EXPECT_FALSE(solve_ik(pitched, point, s.q0, o));
  // A non-finite seed is refused rather than iterated on.
  JointVector bad = s.q0;
  bad(2) = std::nan("");
  EXPECT_FALSE(solve_ik(start.rotation, start.position, bad, 5.0 * kDeg));
}

}  // namespace
}  // namespace palpa::estimation
