#include "tools/sim/world/trace_recorder.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "tools/sim/world/ik.hpp"

namespace palpa::sim {
namespace {

using estimation::Event;
using estimation::EventKind;
using estimation::Phase;

bool calibrates_pads(const World& w, const RecordingPlan& plan) {
  return plan.pad_calibration.value_or(w.config().object.stiffness.kind == StiffnessKind::kRigid);
}

class Recorder {
 public:
  Recorder(World& w, const RecordingPlan& plan) : w_(w), plan_(plan) {
    trace_.header.d_offset = w.config().d_offset;
    trace_.header.label = w.config().object.name;
    trace_.header.rotation_flange_grasp = w.config().rotation_flange_grasp;
    trace_.header.source = "palpa-sim world seed " + std::to_string(w.config().seed) +
                           (w.config().realism.enabled ? ", realistic (docs/sim.md)" : "");
    if (!calibrates_pads(w, plan)) {
      // The gripper's calibrated pad (every trace but a pad calibration's, as in the shared data).
      estimation::PadEstimate pad;
      pad.model = w.config().pad.n == 2.0 ? "quadratic" : "power";
      pad.k = w.config().pad.k;
      pad.n = w.config().pad.n;
      trace_.header.pad = pad;
    }
  }

  estimation::Trace take() { return std::move(trace_); }

  void event(EventKind kind, std::optional<double> width = std::nullopt) {
    Event e;
    e.t = w_.time();
    e.kind = kind;
    e.phase = phase_;
    e.step = step_;
    e.width = width;
    e.sample_index = trace_.samples.size();
    trace_.events.push_back(e);
  }

  void begin(Phase phase) {
    phase_ = phase;
    step_ = 0;
    active_ = true;
    event(EventKind::kPhaseStart);
  }
  // Between phases nothing is sampled (as in the shared traces).
  void end() {
    event(EventKind::kPhaseEnd);
    active_ = false;
  }
  void set_step(int step) { step_ = step; }

  // Steps the world for `seconds`, sampling at the plan's rate; `until` ends it early.
  template <class Until>
  void run(double seconds, Until until) {
    const double period = 1.0 / plan_.sample_rate;
    const double end = w_.time() + seconds;
    while (w_.time() < end - 1e-9) {
      if (w_.time() + 1e-9 >= next_sample_) {
        if (active_) {
          sample();
        }
        next_sample_ += period;
      }
      w_.step();
      if (until()) {
        return;
      }
    }
  }
  void run(double seconds) {
    run(seconds, [] { return false; });
  }

  // Moves the grasp frame to `target` in `duration` (joint waypoints every 10 ms), then waits for
  // the arm to settle. False if the arm cannot reach a waypoint.
  // Poses are the robot's: its measured joints through the nominal tool (World::measured_*).
  bool move_grasp(const GraspPose& target, double duration) {
    const GraspPose start{w_.measured_grasp_rotation(), w_.measured_grasp_position()};
    const Eigen::Quaterniond q0(start.rotation);
    const Eigen::Quaterniond q1(target.rotation);
    estimation::JointVector joints = w_.arm().commanded();
    const int waypoints = std::max(1, static_cast<int>(std::lround(duration / 0.01)));
    for (int i = 1; i <= waypoints; ++i) {
      const double s = static_cast<double>(i) / waypoints;
      const GraspPose p{q0.slerp(s, q1).toRotationMatrix(),
                        start.position + s * (target.position - start.position)};
      auto q = solve_grasp_ik(p, joints, w_.config().rotation_flange_grasp,
                              w_.config().position_flange_grasp);
      if (!q) {
        return false;
      }
      joints = *q;
      w_.arm().command(joints);
      run(duration / waypoints);
    }
    return true;
  }

  bool settle_arm() {
    run(3.0, [&] { return w_.arm().velocity().norm() < 1e-4; });
    return w_.arm().velocity().norm() < 1e-4;
  }

 private:
  void sample() {
    estimation::Sample s;
    s.t = w_.time();
    s.phase = phase_;
    s.step = step_;
    s.width = w_.width_reading();
    s.grip = w_.grip_reading();
    s.f1 = w_.reading(1);
    s.f2 = w_.reading(2);
    if (const RealismSpec& r = w_.config().realism; r.enabled) {
      // The fingertips' 12-bit taxels (the tactile emulator quantises palpa-sim's live readings).
      s.f1 = quantise(s.f1, r.quantisation_force, r.quantisation_moment);
      s.f2 = quantise(s.f2, r.quantisation_force, r.quantisation_moment);
    }
    s.q = w_.arm().position();
    if (phase_ == Phase::kRotate) {
      s.rotation = w_.measured_grasp_rotation();
    }
    if (phase_ == Phase::kSlide) {
      s.v = w_.slide_velocity();
    }
    trace_.samples.push_back(s);
  }

  World& w_;
  const RecordingPlan& plan_;
  estimation::Trace trace_;
  Phase phase_ = Phase::kContact;
  int step_ = 0;
  bool active_ = false;
  double next_sample_ = 0.0;
};

}  // namespace

Result<estimation::Trace> record_exploration(World& w, const RecordingPlan& plan) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  Recorder r(w, plan);
  Gripper& g = w.gripper();
  const bool rigid = w.config().object.stiffness.kind == StiffnessKind::kRigid;
  const bool pad_calibration = calibrates_pads(w, plan);
  if (pad_calibration && !rigid) {
    return fail("a pad calibration needs a rigid object, '" + w.config().object.name + "' is not");
  }
  if (w.object_state() != ObjectState::kOnSupport || g.force() > 0.0) {
    return fail("record_exploration needs a fresh world: object on its support, fingers open");
  }

  // Contact (or pad_calibration on a rigid object): free air, then close slowly.
  r.begin(pad_calibration ? Phase::kPadCalibration : Phase::kContact);
  g.set_force_limit(plan.squeeze_force_limit);
  r.run(0.5);
  g.move(0.0, plan.approach_speed);
  r.run(30.0, [&] { return g.force() > plan.contact_threshold; });
  if (!(g.force() > plan.contact_threshold)) {
    return fail("no contact while closing");
  }
  g.stop();
  r.event(EventKind::kContact, w.width_reading());
  const double contact_width = g.width();
  r.run(0.3);
  auto closing_steps = [&](int steps, double size) {
    for (int i = 1; i <= steps; ++i) {
      const double target = contact_width - size * i;
      if (w.contact().force_at_width(target) > plan.squeeze_force_limit) {
        break;
      }
      r.set_step(i);
      g.move(target, 0.005);
      r.run(2.0, [&] { return !g.moving(); });
      r.run(0.05);
      r.event(EventKind::kSettled);
      r.run(plan.step_hold);
    }
  };
  if (pad_calibration) {
    closing_steps(plan.pad_steps, plan.pad_step);
  }
  r.end();

  // Squeeze: back to the contact position, step 0 is the hold there.
  if (!pad_calibration) {
    r.begin(Phase::kSqueeze);
    g.move(contact_width, 0.005);
    r.run(2.0, [&] { return !g.moving(); });
    r.event(EventKind::kSettled);
    r.run(plan.step_hold);
    // On a rigid object the pads alone take the displacement (f ∝ Δ²): steps of the pad
    // calibration's size give 10 steps below the force limit where 0.3 mm steps gave 4 (the shared
    // traces squeeze their rigid tomato soup can in 0.1 mm steps).
    closing_steps(plan.squeeze_steps, rigid ? plan.pad_step : plan.squeeze_step);
    r.end();
  }

  // Rotate: grip by force control, lift clear of the support, then the poses.
  g.set_force_limit(plan.grip_force);
  g.grasp(0.005);
  r.run(1.0);
  GraspPose base{w.measured_grasp_rotation(), w.measured_grasp_position()};
  base.position.z() += plan.lift;
  if (!r.move_grasp(base, 1.5) || !r.settle_arm() || w.object_state() != ObjectState::kCarried) {
    return fail("could not lift the object");
  }
  r.begin(Phase::kRotate);
  std::vector<std::pair<Eigen::Vector3d, double>> poses;
  if (plan.poses == estimation::PoseSet::kThesis) {
    for (const double deg : estimation::kThesisTiltsDeg) {
      poses.emplace_back(Eigen::Vector3d::UnitX(), deg * kDeg);
    }
  } else {
    const double tilt = plan.tilt_deg * kDeg;
    poses = {{Eigen::Vector3d::UnitX(), 0.0},
             {Eigen::Vector3d::UnitX(), tilt},
             {Eigen::Vector3d::UnitZ(), tilt},
             {Eigen::Vector3d::UnitZ(), -tilt},
             {Eigen::Vector3d::UnitX(), 0.5 * tilt}};
  }
  int step = 0;
  for (const auto& [axis, angle] : poses) {
    r.set_step(step++);
    GraspPose p = base;
    p.rotation = base.rotation * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    if (!r.move_grasp(p, angle == 0.0 ? 0.2 : plan.pose_move) || !r.settle_arm()) {
      return fail("rotate pose " + std::to_string(step - 1) + " is out of the arm's reach");
    }
    if (w.object_state() != ObjectState::kCarried) {
      return fail("the object was lost in the rotate phase");
    }
    r.event(EventKind::kSettled);
    r.run(plan.pose_hold);
  }
  r.end();

  // Back down onto the support, light grip, then slide along grasp −y and back.
  if (!r.move_grasp({base.rotation, base.position - Eigen::Vector3d(0, 0, plan.lift)}, 1.5) ||
      !r.settle_arm() || w.object_state() != ObjectState::kOnSupport) {
    return fail("could not put the object down");
  }
  // The fingers leave the object before the slide's light grip, as palpad's explorer does
  // (explorer.slide_open_margin): the last millimetre of the descent slides the pads along grasp y
  // (gravity's direction) and leaves them sheared at the Coulomb level, which the still hold before
  // the first slide would tare away (μ_s came out 0.02–0.27 for 0.5–0.9).
  g.move(contact_width + plan.slide_open_margin, 0.01);
  // A soft object opens back from the compression of rotate's grip (23 mm for the foam brick at
  // 8 N: 2.5 s at 10 mm/s).
  r.run(5.0, [&] { return !g.moving(); });
  if (g.force() > 0.0) {
    return fail("the fingers did not leave the object before the slide");
  }
  g.set_force_limit(plan.slide_grip);
  g.grasp(0.005);
  r.run(1.5);
  if (w.object_state() != ObjectState::kOnSupport || g.force() <= 0.0) {
    return fail("no slide grip on the object");
  }
  r.begin(Phase::kSlide);
  r.run(1.0);
  double direction = -1.0;
  for (int i = 0; i < 2; ++i) {
    r.set_step(i);
    const double speed = plan.slide_speeds[i];
    GraspPose p{w.measured_grasp_rotation(), w.measured_grasp_position()};
    p.position += direction * speed * plan.slide_time * w.measured_grasp_rotation().col(1);
    if (!r.move_grasp(p, plan.slide_time)) {
      return fail("slide motion out of the arm's reach");
    }
    r.settle_arm();
    r.event(EventKind::kStop);
    r.run(plan.slide_hold);
    direction = -direction;
  }
  r.end();
  return r.take();
}

}  // namespace palpa::sim
