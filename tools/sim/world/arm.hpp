// The iiwa's joints following position commands: per joint a critically damped second-order
// follower (what a stiff position controller looks like from outside), with the velocity limits
// and the position limits of the LBR iiwa 7 R800.
#pragma once

#include "robot/kinematics.hpp"

namespace palpa::sim {

using estimation::JointVector;

struct ArmSpec {
  double bandwidth = 60.0;  // rad/s, natural frequency of the follower
  // Rated joint speeds of the iiwa 7 R800, deg/s.
  JointVector max_speed_deg = (JointVector() << 98, 98, 100, 130, 140, 180, 180).finished();
};

class Arm {
 public:
  Arm(const ArmSpec& spec, const JointVector& q0);

  void command(const JointVector& q) { command_ = q; }
  // Places the arm directly (an emulator that runs its own joint model drives the world this way).
  void set_state(const JointVector& q, const JointVector& qd);
  // External: another model (the FRI emulator's joints) moves the arm through set_state, and step()
  // leaves it where it was put.
  void set_external(bool external) { external_ = external; }
  bool external() const { return external_; }
  void step(double dt);

  const JointVector& position() const { return q_; }
  const JointVector& velocity() const { return qd_; }
  const JointVector& commanded() const { return command_; }
  // True when a joint sits at its limit (the command asked beyond it).
  bool at_limit() const { return at_limit_; }

 private:
  ArmSpec spec_;
  JointVector limits_;
  JointVector q_;
  JointVector qd_ = JointVector::Zero();
  JointVector command_;
  bool at_limit_ = false;
  bool external_ = false;
};

}  // namespace palpa::sim
