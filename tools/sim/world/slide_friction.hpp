// Tangential contact of one finger on an object held fixed (physics.md §3.4): the pad shears
// elastically (F_t = k_t·x) until |F_t| reaches μ_s·F_n, then slips with μ_k·F_n + σ·|v| against
// the motion; when the motion stops the pad stays sheared at the Coulomb level μ_k·F_n.
#pragma once

#include <Eigen/Core>

#include "tools/sim/world/catalog.hpp"

namespace palpa::sim {

class SlideFriction {
 public:
  SlideFriction(double shear_stiffness, const FrictionSpec& friction, double stop_speed = 1e-5);

  // Advances by dt with the finger moving at `velocity` (grasp-frame x–y, relative to the object)
  // under the normal force `normal`. Returns the tangential force the object exerts on the finger.
  Eigen::Vector2d step(const Eigen::Vector2d& velocity, double normal, double dt);

  // Contact lost: the pad relaxes.
  void release();

  Eigen::Vector2d force() const { return force_; }
  Eigen::Vector2d shear() const { return shear_; }  // pad deflection x, m
  bool slipping() const { return slipping_; }

 private:
  double k_t_;
  FrictionSpec friction_;
  double stop_speed_;
  Eigen::Vector2d shear_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d force_ = Eigen::Vector2d::Zero();
  bool slipping_ = false;
};

}  // namespace palpa::sim
