// Scripted motions for the world tests: what an explorer would do, without the daemon.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <string>
#include <vector>

#include "tools/sim/world/ik.hpp"
#include "tools/sim/world/world.hpp"

namespace palpa::sim::testing {

inline Catalog shipped_catalog() {
  auto c = load_catalog(std::string(PALPA_SOURCE_DIR) + "/config/catalog.yaml");
  EXPECT_TRUE(c.ok()) << (c.ok() ? "" : c.error().message);
  return c.ok() ? *c : Catalog{};
}

inline WorldConfig config_for(const std::string& object, std::uint64_t seed) {
  auto c = world_config(shipped_catalog(), object, seed);
  EXPECT_TRUE(c.ok()) << (c.ok() ? "" : c.error().message);
  return c.ok() ? *c : WorldConfig{};
}

// physics.md's model alone: the catalog's realism block switched off, for the tests that hold the
// world to that model exactly.
inline WorldConfig model_config_for(const std::string& object, std::uint64_t seed) {
  WorldConfig c = config_for(object, seed);
  c.realism.enabled = false;
  return c;
}

inline void run_for(World& w, double seconds) {
  w.advance_to(w.time() + seconds);
}

inline GraspPose current_pose(const World& w) {
  return {w.grasp_rotation(), w.grasp_position()};
}

// Moves the grasp frame in a straight line (and a uniform rotation) to `target` in `duration`,
// commanding the joints every 10 ms as a trajectory generator would, then lets the arm settle.
inline void move_grasp(World& w, const GraspPose& target, double duration, double settle = 0.5) {
  const GraspPose start = current_pose(w);
  const Eigen::Quaterniond q0(start.rotation);
  const Eigen::Quaterniond q1(target.rotation);
  estimation::JointVector joints = w.arm().commanded();
  const int waypoints = std::max(1, static_cast<int>(duration / 0.01));
  for (int i = 1; i <= waypoints; ++i) {
    const double s = static_cast<double>(i) / waypoints;
    GraspPose p{q0.slerp(s, q1).toRotationMatrix(),
                start.position + s * (target.position - start.position)};
    auto q = solve_grasp_ik(p, joints, w.config().rotation_flange_grasp,
                            w.config().position_flange_grasp);
    ASSERT_TRUE(q.has_value()) << "no IK solution at waypoint " << i;
    joints = *q;
    w.arm().command(joints);
    run_for(w, duration / waypoints);
  }
  run_for(w, settle);
}

inline void lift(World& w, double height, double duration = 1.0) {
  GraspPose p = current_pose(w);
  p.position.z() += height;
  move_grasp(w, p, duration);
}

// Rotation of the grasp frame about one of its own axes.
inline void rotate_about_grasp_axis(World& w, const Eigen::Vector3d& axis_g, double angle,
                                    double duration = 1.5) {
  GraspPose p = current_pose(w);
  p.rotation = p.rotation * Eigen::AngleAxisd(angle, axis_g).toRotationMatrix();
  move_grasp(w, p, duration);
}

inline void grasp_with(World& w, double force, double speed = 0.01) {
  w.gripper().set_force_limit(force);
  w.gripper().grasp(speed);
  run_for(w, 1.5);
}

// Mean of the sensor frames over `seconds` (each new frame once).
struct Means {
  Wrench f1 = Wrench::Zero();
  Wrench f2 = Wrench::Zero();
  double width = 0.0;
  int frames = 0;
};

inline Means average(World& w, double seconds) {
  Means m;
  const double end = w.time() + seconds;
  double last = w.reading_time(1);
  double width_sum = 0.0;
  while (w.time() < end) {
    w.step();
    if (w.reading_time(1) != last) {
      last = w.reading_time(1);
      m.f1 += w.reading(1);
      m.f2 += w.reading(2);
      width_sum += w.width_reading();
      ++m.frames;
    }
  }
  m.f1 /= m.frames;
  m.f2 /= m.frames;
  m.width = width_sum / m.frames;
  return m;
}

// physics.md §1: f_g = R f_s, τ_g = R τ_s + p × f_g, summed over both fingers.
inline Wrench to_grasp(const Wrench& f1, const Wrench& f2, double d_f) {
  const Eigen::Matrix3d r2 = Eigen::Vector3d(-1.0, 1.0, -1.0).asDiagonal();
  const Eigen::Vector3d p1(0.0, 0.0, -d_f / 2.0);
  const Eigen::Vector3d p2(0.0, 0.0, d_f / 2.0);
  const Eigen::Vector3d f1g = f1.head<3>();
  const Eigen::Vector3d f2g = r2 * f2.head<3>();
  Wrench out;
  out.head<3>() = f1g + f2g;
  out.tail<3>() = f1.tail<3>() + p1.cross(f1g) + r2 * f2.tail<3>() + p2.cross(f2g);
  return out;
}

}  // namespace palpa::sim::testing
