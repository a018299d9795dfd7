#include "tools/sim/world/world.hpp"

#include <algorithm>
#include <cmath>

#include "robot/kinematics.hpp"

namespace palpa::sim {
namespace {

constexpr double kGravity = 9.81;  // m/s², g_b = [0, 0, −kGravity] (physics.md §1)

const Eigen::Matrix3d& sensor_to_grasp(std::size_t i) {
  // physics.md §1: R_s1→g = I, R_s2→g = diag(−1, 1, −1); both are their own inverse.
  static const Eigen::Matrix3d r1 = Eigen::Matrix3d::Identity();
  static const Eigen::Matrix3d r2 = Eigen::Vector3d(-1.0, 1.0, -1.0).asDiagonal();
  return i == 0 ? r1 : r2;
}

}  // namespace

// Everything drawn from the seed before the first step, in a fixed order.
struct World::Draws {
  std::array<SensorParams, 2> params;
  std::array<std::uint64_t, 2> sensor_seeds{};
  std::uint64_t share_seed = 0;
  std::uint64_t gripper_seed = 0;
  std::uint64_t realism_seed = 0;  // drawn last: the other draws do not depend on the realism
  double share_force = 0.5;
  double share_moment = 0.5;

  explicit Draws(const WorldConfig& c) {
    std::mt19937_64 master(c.seed);
    params[0] = draw_sensor_params(c.sensor, master);
    params[1] = draw_sensor_params(c.sensor, master);
    std::uniform_real_distribution<double> share(0.5 - c.share_spread, 0.5 + c.share_spread);
    share_force = share(master);
    share_moment = share(master);
    sensor_seeds = {master(), master()};
    share_seed = master();
    gripper_seed = master();
    realism_seed = master();
  }
};

const char* to_string(ObjectState state) {
  switch (state) {
    case ObjectState::kOnSupport:
      return "on_support";
    case ObjectState::kCarried:
      return "carried";
    case ObjectState::kAway:
      return "away";
    case ObjectState::kNone:
      return "none";
  }
  return "?";
}

Result<WorldConfig> world_config(const Catalog& catalog, std::string_view object,
                                 std::uint64_t seed) {
  auto spec = catalog.object(object);
  if (!spec) {
    return fail(spec.error().message);
  }
  WorldConfig c;
  c.object = *spec;
  c.pad = catalog.pad;
  c.sensor = catalog.sensor;
  c.realism = catalog.realism;
  c.seed = seed;
  return c;
}

Status validate(const WorldConfig& c) {
  if (!(c.dt > 0.0) || c.dt > 0.005) {
    return fail("world dt must be in (0, 5 ms]");
  }
  if (c.sensor.rate * c.dt > 1.0) {
    return fail("the sensor rate must not exceed the world's step rate 1/dt");
  }
  if (auto object = validate_object(c, c.object); !object) {
    return object;
  }
  if (c.initial_width && (*c.initial_width < 0.0 || *c.initial_width > c.gripper.max_width)) {
    return fail("initial width outside the gripper's stroke");
  }
  if (!estimation::within_joint_limits(c.q0)) {
    return fail("start pose q0 outside the joint limits");
  }
  if (!(c.lift_height > c.place_tolerance) || c.place_tolerance < 0.0) {
    return fail("lift_height must exceed place_tolerance");
  }
  if (c.share_spread < 0.0 || c.share_spread > 0.4 || c.share_variation < 0.0 ||
      !(c.share_angle > 0.0)) {
    return fail("weight share parameters out of range");
  }
  if (!(c.pad.shear_stiffness > 0.0) || !(c.shear_damping_ratio >= 0.0)) {
    return fail("the pads' shear stiffness and shear_damping_ratio must be positive");
  }
  return {};
}

Status validate_object(const WorldConfig& c, const ObjectSpec& object) {
  const double contact_width = object.width - c.d_offset;
  if (!(contact_width > 0.0) || contact_width >= c.gripper.max_width) {
    return fail("object '" + object.name + "' (width " + std::to_string(object.width) +
                " m) does not fit between the fingers (stroke " +
                std::to_string(c.gripper.max_width) + " m, d_offset " + std::to_string(c.d_offset) +
                " m)");
  }
  if (!(object.mass > 0.0)) {
    return fail("object '" + object.name + "': its mass must be positive");
  }
  return {};
}

World::World(const WorldConfig& config) : World(config, Draws(config)) {}

World::World(const WorldConfig& config, const Draws& draws)
    : config_(config),
      contact_(config.pad, config.object.stiffness, config.object.width, config.d_offset),
      arm_(config.arm, config.q0),
      gripper_(config.gripper,
               config.initial_width.value_or(std::min(
                   config.gripper.max_width, config.object.width - config.d_offset + 0.005))),
      effects_{SensorEffects(draws.params[0], draws.sensor_seeds[0]),
               SensorEffects(draws.params[1], draws.sensor_seeds[1])},
      realism_(config.realism, draws.realism_seed),
      sensor_realism_{SensorRealism(realism_.sensors[0], realism_.sensor_seeds[0]),
                      SensorRealism(realism_.sensors[1], realism_.sensor_seeds[1])},
      pad_creep_(config.realism),
      friction_{SlideFriction(config.pad.shear_stiffness, config.object.friction),
                SlideFriction(config.pad.shear_stiffness, config.object.friction)},
      share_rng_(draws.share_seed),
      gripper_rng_(draws.gripper_seed),
      share_force_mean_(draws.share_force),
      share_moment_mean_(draws.share_moment),
      share_force_(draws.share_force),
      share_moment_(draws.share_moment) {
  frame_period_steps_ = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::llround(1.0 / (config_.sensor.rate * config_.dt))));
  update_kinematics();
  previous_position_ = grasp_position_;
  previous_rotation_ = rotation_base_grasp_;
  grasp_velocity_.setZero();
  object_position_ = grasp_position_;
  use_object(config_.object);
  rest_position_ = grasp_position_;  // the object was placed between the open fingers
  gripper_.step(0.0, &contact_);
  update_contact_force(0.0);
  update_wrenches(grip_);
  read_sensors(0.0);
  width_reading_ = gripper_.width() + config_.width_noise * normal_(gripper_rng_);
  grip_reading_ = grip_ + config_.grip_noise * normal_(gripper_rng_);
}

void World::use_object(const ObjectSpec& object) {
  config_.object = object;
  contact_ = ContactModel(config_.pad, object.stiffness, object.width, config_.d_offset);
  friction_ = {SlideFriction(config_.pad.shear_stiffness, object.friction),
               SlideFriction(config_.pad.shear_stiffness, object.friction)};
  // The two pads in parallel carry the object; the frequency is bounded so that the explicit
  // integration stays accurate at the world's step (a very light object is then a little softer).
  shear_omega_ =
      std::min(std::sqrt(2.0 * config_.pad.shear_stiffness / object.mass), 0.3 / config_.dt);
}

void World::rest_between_fingers() {
  state_ = ObjectState::kOnSupport;
  rest_position_ = grasp_position_;
  object_position_ = grasp_position_;
  object_velocity_ = grasp_velocity_;
  object_acceleration_.setZero();
  pivot_angle_ = 0.0;
  pivoting_ = false;
  slip_offset_.setZero();
  friction_[0].release();
  friction_[1].release();
}

void World::place_object(const ObjectSpec& object) {
  use_object(object);
  rest_between_fingers();
}

void World::remove_object() {
  state_ = ObjectState::kNone;
  pivot_angle_ = 0.0;
  pivoting_ = false;
  slip_offset_.setZero();
  friction_[0].release();
  friction_[1].release();
}

void World::knock_object() {
  if (state_ != ObjectState::kCarried) {
    return;
  }
  state_ = ObjectState::kAway;
  rest_position_.head<2>() = grasp_position_.head<2>() + Eigen::Vector2d(0.0, kKnockDistance);
  pivot_angle_ = 0.0;
  pivoting_ = false;
  friction_[0].release();
  friction_[1].release();
}

void World::put_back_object() {
  if (state_ == ObjectState::kAway) {
    rest_between_fingers();
  }
}

Eigen::Vector3d World::gravity_in_grasp() const {
  return rotation_base_grasp_.transpose() * Eigen::Vector3d(0.0, 0.0, -kGravity);
}

Eigen::Vector3d World::com_in_grasp() const {
  const Eigen::Vector3d r0(config_.object.com[0], config_.object.com[1], config_.object.com[2]);
  return Eigen::AngleAxisd(pivot_angle_, Eigen::Vector3d::UnitZ()) * r0 + slip_offset_;
}

double World::torsion_limit() const {
  return 2.0 * config_.torsion_coefficient * grip_;
}

void World::update_kinematics() {
  const auto measured = estimation::flange_pose(arm_.position());
  measured_rotation_ = measured.rotation * config_.rotation_flange_grasp;
  measured_position_ = measured.position + measured.rotation * config_.position_flange_grasp;
  if (!config_.realism.enabled) {
    rotation_base_grasp_ = measured_rotation_;
    grasp_position_ = measured_position_;
    return;
  }
  // The true arm: each joint off its measured angle, the tool turned off its nominal rotation.
  const auto flange = estimation::flange_pose(arm_.position() + realism_.joint_offset);
  rotation_base_grasp_ =
      flange.rotation * config_.rotation_flange_grasp * realism_.tool_misalignment;
  grasp_position_ = flange.position + flange.rotation * config_.position_flange_grasp;
}

void World::update_contact_force(double dt) {
  if (!object_between_fingers()) {
    grip_ = pad_creep_.force(0.0, 0.0, false, dt);
    return;
  }
  grip_ = pad_creep_.force(gripper_.force(), contact_.contact_width() - gripper_.width(),
                           gripper_.mode() == GripperMode::kHolding, dt);
}

void World::read_sensors(double frame_dt) {
  for (std::size_t i = 0; i < 2; ++i) {
    if (!config_.realism.enabled) {
      reading_[i] = effects_[i].frame(truth_[i], frame_dt);
      continue;
    }
    reading_[i] = effects_[i].frame(sensor_realism_[i].crosstalk(truth_[i]), frame_dt) +
                  sensor_realism_[i].moment_drift(frame_dt);
  }
}

void World::advance_to(double t) {
  while (time() + 0.5 * config_.dt <= t) {
    step();
  }
}

void World::step() {
  const double dt = config_.dt;
  ++steps_;
  arm_.step(dt);
  update_kinematics();
  grasp_velocity_ = (grasp_position_ - previous_position_) / dt;
  previous_position_ = grasp_position_;
  const double turned =
      Eigen::AngleAxisd(previous_rotation_.transpose() * rotation_base_grasp_).angle();
  previous_rotation_ = rotation_base_grasp_;
  update_object_motion();

  gripper_.step(dt, object_between_fingers() ? &contact_ : nullptr);
  update_contact_force(dt);
  const double grip = grip_;
  update_object_state(grip);
  update_shares(turned);
  update_wrenches(object_between_fingers() ? grip : 0.0);

  if (steps_ % frame_period_steps_ == 0) {
    read_sensors(static_cast<double>(frame_period_steps_) * dt);
    reading_time_ = {time(), time()};
  }
  width_reading_ = gripper_.width() + config_.width_noise * normal_(gripper_rng_);
  grip_reading_ = grip_ + config_.grip_noise * normal_(gripper_rng_);
}

void World::update_object_motion() {
  if (state_ != ObjectState::kCarried) {
    object_position_ = grasp_position_;
    object_velocity_ = grasp_velocity_;
    object_acceleration_.setZero();
    return;
  }
  const double w = shear_omega_;
  const double zeta = config_.shear_damping_ratio;
  object_acceleration_ = w * w * (grasp_position_ - object_position_) +
                         2.0 * zeta * w * (grasp_velocity_ - object_velocity_);
  // Semi-implicit Euler, as the arm.
  object_velocity_ += object_acceleration_ * config_.dt;
  object_position_ += object_velocity_ * config_.dt;
}

void World::update_object_state(double grip) {
  const double height = grasp_position_.z() - rest_position_.z();
  const double weight = config_.object.mass * kGravity;
  const double hold_capacity = 2.0 * config_.object.friction.mu_s * grip;
  switch (state_) {
    case ObjectState::kOnSupport:
      if (height > config_.lift_height) {
        // Raised clear of the support: a grip that holds the weight lifts the object; otherwise
        // the fingers slide off it and it stays behind.
        if (grip > 0.0 && hold_capacity >= weight) {
          state_ = ObjectState::kCarried;
        } else {
          state_ = ObjectState::kAway;
          friction_[0].release();
          friction_[1].release();
        }
      }
      break;
    case ObjectState::kCarried: {
      const Eigen::Vector3d load =
          config_.object.mass * (Eigen::Vector3d(0.0, 0.0, -kGravity) - object_acceleration_);
      if (grip <= 0.0 || hold_capacity < load.norm()) {
        // The grip opened (or can no longer hold it): the object falls onto its support below.
        state_ = ObjectState::kAway;
        rest_position_.head<2>() = grasp_position_.head<2>();
        pivot_angle_ = 0.0;
        pivoting_ = false;
        slip_offset_.setZero();
      } else if (height <= config_.place_tolerance) {
        // Put down where it is now; the support's height stays the one it was picked up from.
        state_ = ObjectState::kOnSupport;
        rest_position_.head<2>() = grasp_position_.head<2>();
        friction_[0].release();
        friction_[1].release();
      }
      break;
    }
    case ObjectState::kAway:
      if ((grasp_position_ - rest_position_).norm() <= config_.capture_radius) {
        state_ = ObjectState::kOnSupport;
      }
      break;
    case ObjectState::kNone:
      break;
  }
}

void World::update_shares(double turned) {
  // Ornstein–Uhlenbeck around the drawn means in the angle the grasp turned (only the sum is
  // determined by the physics): the split changes as the object's weight turns in the grasp and
  // stays while the grasp holds still. (A split wandering in time put a load fluctuation of up to
  // 0.04 N and 0.4 mN·m into the still holds of a recorded trace, beside 0.03 N and 0.5 mN·m of
  // sensor noise; the shared traces' holds show the sensor noise alone.)
  const double a = turned / config_.share_angle;
  const double kick = config_.share_variation * std::sqrt(2.0 * a);
  share_force_ += (share_force_mean_ - share_force_) * a + kick * normal_(share_rng_);
  share_moment_ += (share_moment_mean_ - share_moment_) * a + kick * normal_(share_rng_);
  share_force_ = std::clamp(share_force_, 0.05, 0.95);
  share_moment_ = std::clamp(share_moment_, 0.05, 0.95);
}

void World::update_wrenches(double grip) {
  const double dt = config_.dt;
  const double half = 0.5 * d_f();
  // Grasp-frame forces and moments (about each sensor origin, grasp axes) on finger 1 and 2.
  std::array<Eigen::Vector3d, 2> force{Eigen::Vector3d(0.0, 0.0, -grip),
                                       Eigen::Vector3d(0.0, 0.0, grip)};
  std::array<Eigen::Vector3d, 2> moment{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};

  slide_velocity_.setZero();
  if (state_ == ObjectState::kOnSupport && grip > 0.0) {
    // The object stays where it rests: the fingers move relative to it with the grasp point.
    slide_velocity_ = rotation_base_grasp_.transpose() * grasp_velocity_;
    const Eigen::Vector2d v = slide_velocity_.head<2>();
    for (std::size_t i = 0; i < 2; ++i) {
      force[i].head<2>() += friction_[i].step(v, grip, dt);
      // The support's friction holds part of the squeeze (zero unless the realism is on).
      force[i].head<2>() += realism_.support_shear * grip * realism_.support_direction;
    }
  } else {
    friction_[0].release();
    friction_[1].release();
  }

  pivoting_ = false;
  if (state_ == ObjectState::kCarried) {
    // The object's weight (and its inertia while the grasp accelerates) hangs on the pair.
    const Eigen::Vector3d load =
        config_.object.mass *
        (gravity_in_grasp() - rotation_base_grasp_.transpose() * object_acceleration_);
    // Near the grip's capacity the object creeps along the pads before it falls (realism.hpp).
    slip_offset_ += slip_step(config_.realism, load, 2.0 * config_.object.friction.mu_s * grip, dt);
    Eigen::Vector3d r = com_in_grasp();
    Eigen::Vector3d torque = r.cross(load);
    // Torsion about the grasp line is held by friction only: beyond the limit the object pivots
    // towards hanging below the grasp line, and the fingers carry no more than the limit.
    const double limit = torsion_limit();
    if (std::abs(torque.z()) > limit) {
      pivoting_ = true;
      const double slope = -r.y() * load.y() - r.x() * load.x();  // dτ_z/dφ
      const double direction = -std::copysign(1.0, torque.z()) * (slope < 0.0 ? -1.0 : 1.0);
      pivot_angle_ += direction * config_.pivot_rate * dt;
      torque.z() = std::copysign(limit, torque.z());
    }
    const double s = share_force_;
    force[0] += s * load;
    force[1] += (1.0 - s) * load;
    // Moments about the grasp origin: Σ R τ_s + p × f = τ. The forces' own part is
    // (d_f/2)·e_z × (f_2 − f_1); the sensors' moments take up the rest, shared unevenly.
    const Eigen::Vector3d from_forces = half * Eigen::Vector3d::UnitZ().cross(force[1] - force[0]);
    const Eigen::Vector3d rest = torque - from_forces;
    moment[0] = share_moment_ * rest;
    moment[1] = (1.0 - share_moment_) * rest;
  }

  for (std::size_t i = 0; i < 2; ++i) {
    const Eigen::Matrix3d& r = sensor_to_grasp(i);
    truth_[i].head<3>() = r.transpose() * force[i];
    truth_[i].tail<3>() = r.transpose() * moment[i];
  }
}

}  // namespace palpa::sim
