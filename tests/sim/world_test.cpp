// Physics invariants of the world (physics.md §1–§3), driven as an exploration would drive it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "tests/sim/world_helpers.hpp"

namespace palpa::sim {
namespace {

using namespace palpa::sim::testing;
using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;

// Reading with the sensor's offset (as it is now) and its calibrated crosstalk removed, which is
// what the estimators do with the free-air tare and the squeeze-phase crosstalk fit.
Wrench corrected(const World& w, int finger, const Wrench& reading) {
  Wrench c = reading - w.sensor_offset(finger);
  const auto& p = w.sensor_params(finger);
  c(0) -= p.crosstalk_xy(0) * c(2);
  c(1) -= p.crosstalk_xy(1) * c(2);
  return c;
}

void expect_weight_and_moment(World& w, double force_tol, double moment_tol) {
  ASSERT_EQ(w.object_state(), ObjectState::kCarried);
  const double m = w.config().object.mass;
  const Eigen::Vector3d g = w.gravity_in_grasp();
  const Eigen::Vector3d r = w.com_in_grasp();
  // Exact on the true wrenches (the arm has settled: no inertial load left).
  const Wrench truth = to_grasp(w.true_wrench(1), w.true_wrench(2), w.d_f());
  EXPECT_LT((truth.head<3>() - m * g).norm(), 1e-6);
  EXPECT_LT((truth.tail<3>() - r.cross(m * g)).norm(), 1e-6);
  // Within the noise on the sensor readings, averaged as the rotate phase averages a pose.
  const Means mean = average(w, 1.0);
  const Wrench read = to_grasp(corrected(w, 1, mean.f1), corrected(w, 2, mean.f2), w.d_f());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(read(i), m * g(i), force_tol) << "force axis " << i;
    EXPECT_NEAR(read(3 + i), r.cross(m * g)(i), moment_tol) << "moment axis " << i;
  }
}

TEST(SimWorld, GripShowsAsNegativeFzOnBothSensors) {
  World w(model_config_for("resin_block", 3));
  EXPECT_EQ(w.object_state(), ObjectState::kOnSupport);
  EXPECT_EQ(w.true_wrench(1).norm(), 0.0);  // starts open, in free air
  grasp_with(w, 10.0);
  EXPECT_EQ(w.gripper().mode(), GripperMode::kHolding);
  EXPECT_NEAR(w.gripper().force(), 10.0, 1e-6);
  EXPECT_NEAR(w.true_wrench(1)(2), -10.0, 1e-6);
  EXPECT_NEAR(w.true_wrench(2)(2), -10.0, 1e-6);
  EXPECT_LT(w.reading(1)(2), -9.0);
  EXPECT_LT(w.reading(2)(2), -9.0);
  // Resting on its support: no weight on the fingers.
  EXPECT_LT(w.true_wrench(1).head<2>().norm(), 1e-12);
  // The width is the finger separation, d_f = width + d_offset (physics.md §1).
  EXPECT_NEAR(w.d_f(), 0.040 - std::sqrt(10.0 / 5.3e6), 1e-9);
}

TEST(SimWorld, WeightAndComMomentSumInGraspFrame) {
  World w(model_config_for("resin_block", 3));
  grasp_with(w, 10.0);
  lift(w, 0.06);
  // Start pose: gravity along −y of the grasp frame.
  EXPECT_NEAR(w.gravity_in_grasp().y(), -9.81, 1e-6);
  expect_weight_and_moment(w, 0.01, 4e-4);
  // Sign checks against the known case: the object pulls the pair down (along g_g, heavier than
  // zero), and its COM at +x gives a moment about the grasp line of r_x·m·g_y < 0.
  const Wrench truth = to_grasp(w.true_wrench(1), w.true_wrench(2), w.d_f());
  EXPECT_NEAR(truth(1), -0.348 * 9.81, 1e-6);
  EXPECT_NEAR(truth(5), 0.008 * 0.348 * -9.81, 1e-6);
  // The split between the fingers is uneven: neither carries exactly half.
  EXPECT_GT(std::abs(w.true_wrench(1)(1) - w.true_wrench(2)(1)), 1e-3);
}

TEST(SimWorld, WeightAndMomentHoldAtTiltedPoses) {
  World w(model_config_for("denkmit_m", 11));
  grasp_with(w, 10.0);
  lift(w, 0.06);
  rotate_about_grasp_axis(w, Eigen::Vector3d::UnitX(), 40.0 * kPi / 180.0);
  EXPECT_GT(std::abs(w.gravity_in_grasp().z()),
            5.0);  // gravity now has a share along the grasp line
  expect_weight_and_moment(w, 0.012, 5e-4);
  // Back, then about the grasp line: gravity gains a component along grasp x. (From the start
  // pose joint 6 has little room left for tilting the other way about grasp x.)
  rotate_about_grasp_axis(w, Eigen::Vector3d::UnitX(), -40.0 * kPi / 180.0);
  for (const double angle : {40.0, -80.0}) {
    rotate_about_grasp_axis(w, Eigen::Vector3d::UnitZ(), angle * kPi / 180.0, 2.0);
    EXPECT_GT(std::abs(w.gravity_in_grasp().x()), 5.0);
    expect_weight_and_moment(w, 0.012, 5e-4);
  }
  EXPECT_FALSE(w.pivoting());
}

TEST(SimWorld, PadCalibrationOnTheRigidObjectRecoversThePad) {
  World w(config_for("resin_block", 5));
  w.gripper().set_force_limit(40.0);
  const Means air = average(w, 0.5);  // free-air tare
  const double contact = w.contact().contact_width();
  w.gripper().move(contact + 5e-4, 0.02);  // approach, still in free air
  run_for(w, 1.0);
  std::vector<double> log_d;
  std::vector<double> log_f;
  for (int i = 1; i <= 10; ++i) {
    w.gripper().move(contact - 1.2e-4 * i, 0.005);
    run_for(w, 0.8);
    const Means m = average(w, 0.5);
    const double f = -0.5 * ((m.f1 - air.f1)(2) + (m.f2 - air.f2)(2));
    EXPECT_GT(f, 0.0) << "step " << i << " width " << m.width;
    log_d.push_back(std::log(contact - m.width));
    log_f.push_back(std::log(f));
  }
  // log f = log k + n log Δ, least squares.
  const auto n = static_cast<double>(log_d.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < log_d.size(); ++i) {
    sx += log_d[i];
    sy += log_f[i];
    sxx += log_d[i] * log_d[i];
    sxy += log_d[i] * log_f[i];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double k = std::exp((sy - slope * sx) / n);
  EXPECT_NEAR(slope, 2.0, 0.03);
  EXPECT_NEAR(k / 5.3e6, 1.0, 0.15);  // k correlates with n; with n fixed at 2:
  double num = 0, den = 0;
  for (std::size_t i = 0; i < log_d.size(); ++i) {
    const double d2 = std::exp(2 * log_d[i]);
    num += std::exp(log_f[i]) * d2;
    den += d2 * d2;
  }
  EXPECT_NEAR(num / den / 5.3e6, 1.0, 0.01);
}

TEST(SimWorld, SqueezingALinearObjectRecoversItsStiffness) {
  World w(config_for("denkmit_m", 7));
  w.gripper().set_force_limit(40.0);
  const Means air = average(w, 0.5);
  const double contact = w.contact().contact_width();
  w.gripper().move(contact + 5e-4, 0.02);  // approach, still in free air
  run_for(w, 1.0);
  double num = 0, den = 0;
  for (int i = 1; i <= 10; ++i) {
    w.gripper().move(contact - 3e-4 * i, 0.005);
    run_for(w, 0.8);
    const Means m = average(w, 0.5);
    const double f = -0.5 * ((m.f1 - air.f1)(2) + (m.f2 - air.f2)(2));
    // Subtract the pads' share of the closure with the catalog pad (physics.md §3.3).
    const double delta = (contact - m.width) - std::sqrt(f / 5.3e6);
    num += f * delta;
    den += delta * delta;
  }
  EXPECT_NEAR(num / den / 3418.0, 1.0, 0.02);
}

TEST(SimWorld, ClampOnBlockStopsAtTheForceLimit) {
  World w(config_for("denkmit_m", 7));
  w.gripper().set_force_limit(6.0);
  w.gripper().move(0.0, 0.02);
  run_for(w, 3.0);
  EXPECT_EQ(w.gripper().mode(), GripperMode::kBlocked);
  EXPECT_NEAR(w.gripper().force(), 6.0, 1e-6);
}

struct SlideRun {
  double peak_ratio_truth = 0.0;  // max |F_t| / F_n of one finger, true wrench
  double peak_ratio_read = 0.0;   // of the pair, tared readings, per sensor frame
  double sliding_ratio = 0.0;     // mean while sliding, after the break-away
  double plateau_ratio = 0.0;     // mean after the stop
  double speed = 0.0;
};

SlideRun slide(const std::string& object, double grip, double speed, double distance) {
  World w(config_for(object, 21));
  const Means air = average(w, 0.3);
  grasp_with(w, grip);
  SlideRun out;
  // Along −y of the grasp frame (down the object's side), then stop and hold.
  GraspPose target = current_pose(w);
  target.position -= distance * w.grasp_rotation().col(1);
  const GraspPose start = current_pose(w);
  estimation::JointVector joints = w.arm().commanded();
  const double duration = distance / speed;
  const int waypoints = static_cast<int>(duration / 0.01);
  double ratio_sum = 0.0;
  int ratio_count = 0;
  bool broke = false;
  double last = w.reading_time(1);
  auto sample = [&](bool moving) {
    w.step();
    const Wrench t1 = w.true_wrench(1);
    out.peak_ratio_truth = std::max(out.peak_ratio_truth, t1.head<2>().norm() / -t1(2));
    broke = broke || w.slipping();
    if (w.reading_time(1) != last) {
      last = w.reading_time(1);
      const Wrench g = to_grasp(w.reading(1) - air.f1, w.reading(2) - air.f2, w.d_f());
      const double normal = -(w.reading(1) - air.f1)(2) - (w.reading(2) - air.f2)(2);
      out.peak_ratio_read = std::max(out.peak_ratio_read, g.head<2>().norm() / normal);
      if (moving && broke && w.slipping()) {
        ratio_sum += g.head<2>().norm() / normal;
        ++ratio_count;
        out.speed = w.slide_velocity().head<2>().norm();
      }
    }
  };
  for (int i = 1; i <= waypoints; ++i) {
    const double s = static_cast<double>(i) / waypoints;
    GraspPose p{start.rotation, start.position + s * (target.position - start.position)};
    auto q = solve_grasp_ik(p, joints, w.config().rotation_flange_grasp,
                            w.config().position_flange_grasp);
    EXPECT_TRUE(q.has_value());
    joints = *q;
    w.arm().command(joints);
    for (int k = 0; k < 10; ++k) {
      sample(true);
    }
  }
  EXPECT_TRUE(broke);
  EXPECT_EQ(w.object_state(), ObjectState::kOnSupport);
  out.sliding_ratio = ratio_sum / ratio_count;
  run_for(w, 0.5);
  const Means hold = average(w, 1.0);
  const Wrench g = to_grasp(hold.f1 - air.f1, hold.f2 - air.f2, w.d_f());
  out.plateau_ratio = g.head<2>().norm() / (-(hold.f1 - air.f1)(2) - (hold.f2 - air.f2)(2));
  return out;
}

TEST(SimWorld, SlideBreaksAwayAtMuSAndSettlesAtMuK) {
  const double grip = 4.0;
  const double speed = 0.0025;
  const SlideRun r = slide("denkmit_m", grip, speed, 0.005);
  // Break-away at μ_s·F_n: the peak is μ_s to within one step of the stick ramp (k_t·v·dt / F_n).
  EXPECT_LE(r.peak_ratio_truth, 0.82 + 1e-9);
  EXPECT_GE(r.peak_ratio_truth, 0.82 - 2500.0 * speed * 0.002 / grip);
  EXPECT_NEAR(r.peak_ratio_read, 0.82, 0.03);
  EXPECT_NEAR(r.speed, speed, 2e-4);
  // Sliding: μ_k + σ·v / F_n; after the stop the pad stays at μ_k (the tare leaves the grip's
  // crosstalk in, hence the tolerance).
  EXPECT_NEAR(r.sliding_ratio, 0.66 + 0.4 * speed / grip, 0.02);
  EXPECT_NEAR(r.plateau_ratio, 0.66, 0.02);
}

TEST(SimWorld, PivotsWhenTheMomentAboutTheGraspLineExceedsTorsionalFriction) {
  for (const double grip : {5.0, 20.0}) {
    World w(config_for("ycb_006_mustard_bottle", 9));  // COM 20 mm off the grasp line along −y
    grasp_with(w, grip);
    lift(w, 0.06);
    EXPECT_FALSE(w.pivoting());
    rotate_about_grasp_axis(w, Eigen::Vector3d::UnitZ(), 45.0 * kPi / 180.0);
    const Wrench truth = to_grasp(w.true_wrench(1), w.true_wrench(2), w.d_f());
    EXPECT_LE(std::abs(truth(5)), w.torsion_limit() + 1e-9);
    if (grip < 10.0) {
      // 0.603 kg · 9.81 · 0.02 m · sin 45° ≈ 0.084 N·m > 2 · 0.004 m · 5 N.
      EXPECT_GT(std::abs(w.pivot_angle()), 0.1) << "grip " << grip;
    } else {
      EXPECT_EQ(w.pivot_angle(), 0.0) << "grip " << grip;
    }
  }
}

TEST(SimWorld, ObjectFallsWhenTheGripOpens) {
  World w(config_for("resin_block", 4));
  grasp_with(w, 10.0);
  lift(w, 0.06);
  ASSERT_EQ(w.object_state(), ObjectState::kCarried);
  w.gripper().release(0.06, 0.05);
  run_for(w, 0.5);
  EXPECT_EQ(w.object_state(), ObjectState::kAway);
  EXPECT_EQ(w.true_wrench(1).norm(), 0.0);
  EXPECT_EQ(w.true_wrench(2).norm(), 0.0);
  // Nothing between the fingers any more.
  w.gripper().grasp(0.05);
  run_for(w, 2.0);
  EXPECT_EQ(w.gripper().mode(), GripperMode::kNoPartFound);
}

TEST(SimWorld, ObjectStaysOnItsSupportBelowTheLiftHeight) {
  World w(config_for("resin_block", 4));
  grasp_with(w, 10.0);
  lift(w, 0.03);  // less than lift_height: the fingers slide up the object's side
  EXPECT_EQ(w.object_state(), ObjectState::kOnSupport);
  lift(w, 0.02);
  EXPECT_EQ(w.object_state(), ObjectState::kCarried);
  lift(w, -0.05);  // back down onto the support
  EXPECT_EQ(w.object_state(), ObjectState::kOnSupport);
}

TEST(SimWorld, FreeAirReadingsCarryNoiseAndOffset) {
  World w(config_for("denkmit_m", 13));
  std::vector<double> fx;
  double last = w.reading_time(1);
  while (fx.size() < 5000) {
    w.step();
    if (w.reading_time(1) != last) {
      last = w.reading_time(1);
      fx.push_back(w.reading(1)(0));
    }
  }
  double mean = 0, var = 0;
  for (double v : fx) {
    mean += v;
  }
  mean /= static_cast<double>(fx.size());
  for (double v : fx) {
    var += (v - mean) * (v - mean);
  }
  var /= static_cast<double>(fx.size() - 1);
  const SensorParams& p = w.sensor_params(1);
  EXPECT_NEAR(std::sqrt(var) / p.noise_force, 1.0, 0.05);
  EXPECT_NEAR(mean, p.bias(0), 5 * p.noise_force / std::sqrt(5000.0) + 0.01);
  EXPECT_LE(std::abs(p.bias(0)), 0.3);
  EXPECT_GE(std::abs(p.crosstalk_xy(0)), 0.015);
  EXPECT_LE(std::abs(p.crosstalk_xy(0)), 0.03);
  // The sensor frames come at the catalog rate (500 per second).
  EXPECT_NEAR(w.time(), 10.0, 0.01);
}

std::vector<double> scripted_readings(std::uint64_t seed) {
  World w(config_for("denkmit_m", seed));
  std::vector<double> out;
  auto record = [&](double seconds) {
    const double end = w.time() + seconds;
    while (w.time() < end) {
      w.step();
      for (int f : {1, 2}) {
        for (int i = 0; i < 6; ++i) {
          out.push_back(w.reading(f)(i));
        }
      }
      out.push_back(w.width_reading());
    }
  };
  record(0.2);
  w.gripper().set_force_limit(8.0);
  w.gripper().grasp(0.02);
  record(1.0);
  GraspPose p = current_pose(w);
  p.position.z() += 0.05;
  w.arm().command(*solve_grasp_ik(p, w.arm().commanded(), w.config().rotation_flange_grasp,
                                  w.config().position_flange_grasp));
  record(1.5);
  return out;
}

TEST(SimWorld, SameSeedSameWorldDifferentSeedDifferentWorld) {
  const auto a = scripted_readings(42);
  const auto b = scripted_readings(42);
  const auto c = scripted_readings(43);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  ASSERT_EQ(a.size(), c.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    differing += a[i] != c[i] ? 1u : 0u;
  }
  EXPECT_GT(differing, a.size() * 9 / 10);
}

TEST(SimWorld, ArmFollowsCommandsWithinItsLimits) {
  World w(config_for("denkmit_m", 1));
  estimation::JointVector q = w.arm().position();
  q(0) += 0.2;
  w.arm().command(q);
  run_for(w, 3.0);
  EXPECT_NEAR(w.arm().position()(0), q(0), 1e-6);
  q(1) = 3.0;  // beyond the 120° limit of joint 2
  w.arm().command(q);
  run_for(w, 5.0);
  EXPECT_NEAR(w.arm().position()(1), 120.0 * kPi / 180.0, 1e-12);
  EXPECT_TRUE(w.arm().at_limit());
}

TEST(SimWorld, UnknownObjectAndObjectsThatDoNotFit) {
  auto c = world_config(shipped_catalog(), "teapot", 1);
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(c.error().message, HasSubstr("unknown object 'teapot'"));
  auto ok = world_config(shipped_catalog(), "ycb_054_softball", 1);
  ASSERT_TRUE(ok.ok());
  EXPECT_TRUE(validate(*ok).ok());
  ok->object.width = 0.15;
  auto v = validate(*ok);
  ASSERT_FALSE(v.ok());
  EXPECT_THAT(v.error().message, HasSubstr("does not fit between the fingers"));
}

}  // namespace
}  // namespace palpa::sim
