#include "tools/sim/world/slide_friction.hpp"

namespace palpa::sim {

SlideFriction::SlideFriction(double shear_stiffness, const FrictionSpec& friction,
                             double stop_speed)
    : k_t_(shear_stiffness), friction_(friction), stop_speed_(stop_speed) {}

void SlideFriction::release() {
  shear_.setZero();
  force_.setZero();
  slipping_ = false;
}

Eigen::Vector2d SlideFriction::step(const Eigen::Vector2d& velocity, double normal, double dt) {
  if (!(normal > 0.0)) {
    release();
    return force_;
  }
  const double speed = velocity.norm();
  const double coulomb = friction_.mu_k * normal;
  if (slipping_ && speed > stop_speed_) {
    // Sliding: the pad is dragged behind the contact at the Coulomb level, the viscous part acts
    // only while the surfaces move.
    const Eigen::Vector2d dir = velocity / speed;
    shear_ = dir * (coulomb / k_t_);
    force_ = -dir * (coulomb + friction_.sigma * speed);
    return force_;
  }
  // Stick (or the motion just stopped: the pad keeps its shear at the last Coulomb level). The
  // contact point stays on the object, so the finger's displacement shears the pad.
  slipping_ = false;
  const Eigen::Vector2d trial = shear_ + velocity * dt;
  if (k_t_ * trial.norm() <= friction_.mu_s * normal) {
    shear_ = trial;
    force_ = -k_t_ * shear_;
    return force_;
  }
  // Break-away: from here on the contact slides.
  slipping_ = true;
  const Eigen::Vector2d dir = speed > 0.0 ? Eigen::Vector2d(velocity / speed) : trial.normalized();
  shear_ = dir * (coulomb / k_t_);
  force_ = -dir * (coulomb + friction_.sigma * speed);
  return force_;
}

}  // namespace palpa::sim
