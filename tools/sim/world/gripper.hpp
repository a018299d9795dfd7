// The WSG 50's fingers: by position (pre-position, clamp on block: the motion stops where the grip
// force reaches the force limit) or grasping under a force limit, then holding the part by force
// control. The object's side is the ContactModel (pads and object in series).
#pragma once

#include <optional>

#include "tools/sim/world/contact.hpp"

namespace palpa::sim {

struct GripperSpec {
  double max_width = 0.110;           // m, stroke of the WSG 50-110
  double max_speed = 0.420;           // m/s
  double acceleration = 0.5;          // m/s²
  double max_force = 80.0;            // N
  double force_time_constant = 0.02;  // s, of the force loop while holding
};

enum class GripperMode {
  kIdle,         // standing still (after a motion ended or was stopped)
  kMoving,       // pre-position towards a target width
  kBlocked,      // a position motion stopped at the force limit
  kGrasping,     // closing until contact
  kHolding,      // force control at the force limit on a part
  kNoPartFound,  // a grasp closed to its end without touching anything
  kPartLost,     // holding, and the part left the fingers
};
const char* to_string(GripperMode mode);

class Gripper {
 public:
  Gripper(const GripperSpec& spec, double width);

  void move(double width, double speed);  // pre-position (clamp on block)
  // Closes until contact, then holds at the force limit; gives up (kNoPartFound) at
  // `give_up_width`.
  void grasp(double speed, double give_up_width = 0.0);
  // Moves at a signed speed (positive opens) until the end of the stroke or a block.
  void velocity(double speed);
  void release(double width, double speed);  // open to `width`
  void stop();
  void set_force_limit(double force);
  void set_acceleration(double acceleration);
  // Places the fingers directly (an emulator that runs its own finger motion drives the world so).
  void set_width(double width);

  // `contact`: the object between the fingers, or none.
  void step(double dt, const ContactModel* contact);

  double width() const { return width_; }
  double speed() const { return velocity_; }  // m/s, positive opening
  double force() const { return force_; }     // N, true grip force
  double force_limit() const { return force_limit_; }
  GripperMode mode() const { return mode_; }
  bool moving() const;

 private:
  // Moves towards `target` at up to `speed` with the acceleration limit; true once it is there.
  bool drive_towards(double target, double speed, double dt);

  GripperSpec spec_;
  double width_;
  double velocity_ = 0.0;
  double force_ = 0.0;
  double force_limit_ = 10.0;
  double target_ = 0.0;
  double speed_ = 0.0;
  double acceleration_;
  bool velocity_mode_ = false;
  GripperMode mode_ = GripperMode::kIdle;
};

}  // namespace palpa::sim
