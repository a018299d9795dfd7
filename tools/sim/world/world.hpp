// The physical world of palpa-sim, stepped with a fixed dt: the arm carrying the gripper through
// the tool transform, the gripper's fingers against the pads and the object, the object on its
// support or carried by the fingers, and what each fingertip sensor reads (docs/sim.md describes
// the model).
//
// Pure and deterministic: no sockets, no wall clock; the same configuration and seed and the same
// calls at the same steps give bit-identical output.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string_view>

#include "palpa/result.hpp"
#include "robot/kinematics.hpp"
#include "tools/sim/world/arm.hpp"
#include "tools/sim/world/catalog.hpp"
#include "tools/sim/world/contact.hpp"
#include "tools/sim/world/gripper.hpp"
#include "tools/sim/world/pad_creep.hpp"
#include "tools/sim/world/realism.hpp"
#include "tools/sim/world/sensor_effects.hpp"
#include "tools/sim/world/slide_friction.hpp"

namespace palpa::sim {

struct WorldConfig {
  ObjectSpec object;
  PadSpec pad;
  SensorSpec sensor;
  // The effects outside physics.md's model (realism.hpp); off unless the catalog switches them on.
  RealismSpec realism;
  std::uint64_t seed = 1;
  double dt = 0.001;         // s, world step
  double d_offset = -0.008;  // m, d_f = width + d_offset (physics.md §1)
  // Tool transform flange → grasp: the rotation of the test traces' header, the grasp point 0.2 m
  // out along the flange axis (WSG 50 plus fingers).
  Eigen::Matrix3d rotation_flange_grasp =
      (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();
  Eigen::Vector3d position_flange_grasp{0.0, 0.0, 0.20};
  // Start pose: grasp line horizontal, gravity along −y of the grasp frame (the traces' start
  // pose).
  estimation::JointVector q0 =
      (estimation::JointVector() << 0, 0.6, 0, -1.2, 0, 1.34159, 0).finished();
  ArmSpec arm;
  GripperSpec gripper;
  std::optional<double> initial_width;  // m; default: 5 mm wider than the contact width
  // Support rule (docs/sim.md): the object rests on its support, its grasp point at the height
  // where it was placed; it leaves the support only once the grasp point is `lift_height` above
  // that with a grip that can hold it, and is put down again when the grasp point comes back to
  // within `place_tolerance` of that height.
  double lift_height = 0.04;
  double place_tolerance = 0.001;
  double capture_radius = 0.02;        // m: fingers back around an object left on its support
  double torsion_coefficient = 0.004;  // m: torsional friction limit per finger = this · grip force
  double pivot_rate = 1.0;             // rad/s while the object pivots in the grasp
  // A carried object hangs on the pads' tangential compliance (pad.shear_stiffness per finger): it
  // follows the grasp point as a damped mass-spring, so what the fingers carry is the object's own
  // acceleration, not the grasp point's (which the arm's discrete joint updates make jerky).
  double shear_damping_ratio = 0.7;
  // Uneven weight share between the fingers: mean drawn in 0.5 ± share_spread; it is redistributed
  // as the grasp turns and stays while the grasp holds still (Ornstein–Uhlenbeck in the angle
  // turned: σ share_variation, correlation angle share_angle), so every pose has its own split and
  // a still hold carries no load fluctuation, as in the shared traces.
  double share_spread = 0.15;
  double share_variation = 0.1;
  double share_angle = 0.5;   // rad
  double width_noise = 2e-6;  // m, σ of the width encoder reading
  double grip_noise = 0.05;   // N, σ of the gripper's own force reading
};

// The configuration for one catalog object with everything else at its defaults.
Result<WorldConfig> world_config(const Catalog& catalog, std::string_view object,
                                 std::uint64_t seed);
// Checks what the world relies on (dt, rates, the object fitting the stroke, ...).
Status validate(const WorldConfig& config);
// The object's part of validate(): `object` fits between the fingers of `config`'s gripper and has
// a mass (what World::place_object relies on).
Status validate_object(const WorldConfig& config, const ObjectSpec& object);

enum class ObjectState {
  kOnSupport,  // resting on its support between the fingers: no weight on them
  kCarried,    // lifted: its weight and the moment of its COM hang on the fingers
  kAway,       // on its support, but not between the fingers (fell, or the fingers left it)
  kNone,       // no object in the cell (the operator took it away): the fingers close on nothing
};
const char* to_string(ObjectState state);

class World {
 public:
  explicit World(const WorldConfig& config);  // config must pass validate()

  void step();
  // Steps until time() reaches t (no step when it already has).
  void advance_to(double t);
  double time() const { return static_cast<double>(steps_) * config_.dt; }
  std::uint64_t steps() const { return steps_; }
  const WorldConfig& config() const { return config_; }

  Arm& arm() { return arm_; }
  const Arm& arm() const { return arm_; }
  Gripper& gripper() { return gripper_; }
  const Gripper& gripper() const { return gripper_; }
  const ContactModel& contact() const { return contact_; }

  // Kinematics of this step: the true grasp frame, where the object and the sensors are.
  const Eigen::Matrix3d& grasp_rotation() const { return rotation_base_grasp_; }  // R_b→g
  const Eigen::Vector3d& grasp_position() const { return grasp_position_; }       // base frame
  // What the robot believes: the measured joints through the nominal tool transform. The same as
  // the true frame unless the realistic world's joint offsets and tool misalignment are on.
  const Eigen::Matrix3d& measured_grasp_rotation() const { return measured_rotation_; }
  const Eigen::Vector3d& measured_grasp_position() const { return measured_position_; }
  Eigen::Vector3d gravity_in_grasp() const;  // g_g
  double d_f() const { return gripper_.width() + config_.d_offset; }

  ObjectState object_state() const { return state_; }
  bool has_object() const { return state_ != ObjectState::kNone; }
  // On its support between the fingers or carried by them: the fingers can touch it.
  bool object_between_fingers() const {
    return state_ == ObjectState::kOnSupport || state_ == ObjectState::kCarried;
  }
  // The operator's hands (tools/sim/operator/hands.hpp decides when they may act; these only do).
  // place_object: `object` (which must pass validate_object) becomes the world's object, resting on
  // its support between the fingers where the grasp point is now; any object before it is gone.
  void place_object(const ObjectSpec& object);
  void remove_object();  // no object in the cell any more
  // The object (one that is away) back on its support between the fingers, at the grasp point now.
  void put_back_object();
  // A knock (the operator's hand, or a test of a drop): a carried object falls out of the fingers
  // and lands kKnockDistance beside where it hung (base y), away until it is put back.
  void knock_object();
  static constexpr double kKnockDistance = 0.1;  // m: well beyond capture_radius
  const Eigen::Vector3d& object_rest_position() const { return rest_position_; }
  // The COM now: the catalog COM turned by any pivot, moved by any translational slip.
  Eigen::Vector3d com_in_grasp() const;
  const Eigen::Vector3d& slip_offset() const { return slip_offset_; }  // grasp frame, m
  double pivot_angle() const { return pivot_angle_; }
  bool pivoting() const { return pivoting_; }
  double torsion_limit() const;  // N·m, both fingers together, at the present grip
  // N, the grip force the contact carries: the gripper's elastic model's, with the realistic
  // world's creep and hysteresis.
  double grip_force() const { return grip_; }
  // Fingers' velocity relative to the object, grasp frame (zero unless it rests on its support).
  const Eigen::Vector3d& slide_velocity() const { return slide_velocity_; }
  bool slipping() const { return friction_[0].slipping(); }

  // What the object exerts on each finger, in that sensor's frame (physics.md §1), and what the
  // sensor reads: the latest frame (at the catalog's sensor rate) with all effects of physics.md §2
  // except quantisation (the tactile emulator's forward model applies that).
  const Wrench& true_wrench(int finger) const { return truth_[index(finger)]; }
  const Wrench& reading(int finger) const { return reading_[index(finger)]; }
  double reading_time(int finger) const { return reading_time_[index(finger)]; }
  const SensorParams& sensor_params(int finger) const { return effects_[index(finger)].params(); }
  const SensorRealismParams& sensor_realism(int finger) const {
    return sensor_realism_[index(finger)].params();
  }
  const RealismDraws& realism_draws() const { return realism_; }
  Wrench sensor_offset(int finger) const { return effects_[index(finger)].offset(); }
  double weight_share() const { return share_force_; }  // finger 1's share of the weight

  double width_reading() const { return width_reading_; }  // m, the encoder with its noise
  double grip_reading() const { return grip_reading_; }    // N, the gripper's force reading

 private:
  struct Draws;
  World(const WorldConfig& config, const Draws& draws);
  static std::size_t index(int finger) { return finger == 2 ? 1 : 0; }
  void update_kinematics();
  void update_object_motion();
  void update_object_state(double grip);
  void update_wrenches(double grip);
  void update_shares(double turned);
  void update_contact_force(double dt);  // grip_ from the gripper's force, creep and hysteresis
  void read_sensors(double frame_dt);    // a new frame of both fingertips
  void use_object(const ObjectSpec& object);  // contact, friction and carriage of `object`
  void rest_between_fingers();                // on its support at the grasp point, not pivoted

  WorldConfig config_;
  ContactModel contact_;
  Arm arm_;
  Gripper gripper_;
  std::array<SensorEffects, 2> effects_;
  RealismDraws realism_;
  std::array<SensorRealism, 2> sensor_realism_;
  PadCreep pad_creep_;
  std::array<SlideFriction, 2> friction_;
  std::mt19937_64 share_rng_;
  std::mt19937_64 gripper_rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uint64_t steps_ = 0;
  std::uint64_t frame_period_steps_ = 1;

  Eigen::Matrix3d rotation_base_grasp_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d previous_rotation_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d grasp_position_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d measured_rotation_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d measured_position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d grasp_velocity_ = Eigen::Vector3d::Zero();  // base frame
  // The carried object on the pads' shear compliance (base frame); at rest relative to the grasp
  // point while it is not carried.
  Eigen::Vector3d object_position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d object_velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d object_acceleration_ = Eigen::Vector3d::Zero();
  double shear_omega_ = 0.0;  // rad/s, natural frequency of that mass-spring
  Eigen::Vector3d slide_velocity_ = Eigen::Vector3d::Zero();

  ObjectState state_ = ObjectState::kOnSupport;
  Eigen::Vector3d rest_position_ = Eigen::Vector3d::Zero();
  double pivot_angle_ = 0.0;
  bool pivoting_ = false;
  Eigen::Vector3d slip_offset_ = Eigen::Vector3d::Zero();
  double grip_ = 0.0;

  double share_force_mean_ = 0.5;
  double share_moment_mean_ = 0.5;
  double share_force_ = 0.5;
  double share_moment_ = 0.5;

  std::array<Wrench, 2> truth_{Wrench::Zero(), Wrench::Zero()};
  std::array<Wrench, 2> reading_{Wrench::Zero(), Wrench::Zero()};
  std::array<double, 2> reading_time_{0.0, 0.0};
  double width_reading_ = 0.0;
  double grip_reading_ = 0.0;
};

}  // namespace palpa::sim
