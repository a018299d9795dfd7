#include "daemon/explorer/explorer.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "daemon/explorer/motion.hpp"
#include "estimation/estimate_trace.hpp"
#include "estimation/pose_planner.hpp"

namespace palpa::daemon::explorer {
namespace {

using estimation::Event;
using estimation::EventKind;
using estimation::Wrench;

constexpr std::size_t kReasonCapacity = 256;
constexpr std::size_t kMaxPhases = 5;

enum class Stage {
  kIdle,
  kWaitCommanding,  // start() accepted, waiting for the first commanding cycle
  kTare,            // contact / pad_calibration: fingers in free air, averaging the offsets
  kApproach,        // closing slowly until the tared normal force passes the threshold
  kContactHold,
  kStepMove,    // pad_calibration / squeeze: gripper moving to the step's width
  kStepSettle,  // gripper stopped, waiting step_settle
  kStepHold,    // averaging the step
  kGrip,        // rotate / slide: force-controlled grasp, then grip_settle
  kLift,        // rotate: up to the planned start pose (not sampled)
  kPoseMove,
  kPoseHold,
  kPutDown,      // rotate: back onto the support (not sampled)
  kSlideOpen,    // slide: fingers off the object before the light grip (not sampled)
  kSlideSettle,  // slide: light grip, arm still
  kSlideMove,
  kSlideStop,  // motion ended, waiting for the arm to stand still
  kSlideHold,
  kSlideReturn,  // slide: gripper opened, arm back to the start (not sampled)
};

const char* const kFingerSilent[2] = {"finger 1: no data or faulted", "finger 2: no data or faulted"};
const char* const kFingerOld[2] = {"finger 1: latest sample older than max_finger_age",
                                   "finger 2: latest sample older than max_finger_age"};
const char* const kFingerForce[2] = {"finger 1: force above limits.max_force",
                                     "finger 2: force above limits.max_force"};
const char* const kFingerTorque[2] = {"finger 1: moment above limits.max_torque",
                                      "finger 2: moment above limits.max_torque"};

bool valid_phase_list(const std::vector<Phase>& phases, std::string& why) {
  if (phases.empty()) {
    why = "the phase list is empty";
    return false;
  }
  if (phases.size() > kMaxPhases) {
    why = "the phase list has more than 5 phases";
    return false;
  }
  for (std::size_t i = 0; i < phases.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (phases[i] == phases[j]) {
        why = std::string("phase ") + estimation::to_string(phases[i]) + " is listed twice";
        return false;
      }
    }
  }
  // Every phase works from the contact width and the free-air tare: the approach comes first.
  const bool approach_first = phases.front() == Phase::kContact || phases.front() == Phase::kPadCalibration;
  if (!approach_first) {
    why = std::string("the first phase must be contact or pad_calibration (the approach), got ") +
          estimation::to_string(phases.front());
    return false;
  }
  for (std::size_t i = 1; i < phases.size(); ++i) {
    if (phases[i] == Phase::kContact || phases[i] == Phase::kPadCalibration) {
      why = std::string("phase ") + estimation::to_string(phases[i]) +
            " approaches the object and can only come first";
      return false;
    }
  }
  return true;
}

bool has(const std::vector<Phase>& phases, Phase p) {
  return std::find(phases.begin(), phases.end(), p) != phases.end();
}

}  // namespace

const char* to_string(GripperCommandKind kind) {
  switch (kind) {
    case GripperCommandKind::kMove:
      return "move";
    case GripperCommandKind::kGrasp:
      return "grasp";
    case GripperCommandKind::kRelease:
      return "release";
    case GripperCommandKind::kStop:
      return "stop";
    case GripperCommandKind::kSetForceLimit:
      return "set_force_limit";
  }
  return "unknown";
}

const char* to_string(RunStatus status) {
  return status == RunStatus::kCompleted ? "completed" : "aborted";
}

struct Explorer::State {
  // Kept between runs.
  bool have_q = false;
  JointVector last_q = JointVector::Zero();
  double last_t = 0.0;
  std::optional<JointVector> hold;  // what idle cycles command after a run

  // The run.
  bool running = false;
  Stage stage = Stage::kIdle;
  std::vector<Phase> phases;
  std::size_t phase_index = 0;
  std::optional<Phase> phase;  // the phase being run or prepared
  bool sampling = false;       // between phase_start and phase_end
  int step = 0;
  bool clock_started = false;
  double wait_since = -1.0;
  double t0 = 0.0;   // run clock of the first commanding cycle
  double now = 0.0;  // s since t0
  double stage_t0 = 0.0;
  double next_sample = 0.0;

  // Plan made in start().
  JointVector q_start = JointVector::Zero();
  bool need_arm = false;
  JointVector q_lift = JointVector::Zero();
  std::vector<JointVector> poses;
  std::vector<JointVector> slide_ends;
  std::vector<std::string> plan_warnings;

  // Arm.
  JointMotion motion;
  JointVector target = JointVector::Zero();
  JointVector prev_q = JointVector::Zero();
  double prev_t = 0.0;
  bool have_prev = false;
  double still_since = -1.0;
  Eigen::Vector3d prev_flange = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_grasp = Eigen::Vector3d::Zero();

  // Fingers and gripper.
  std::array<Wrench, 2> tare{Wrench::Zero(), Wrench::Zero()};
  std::array<Wrench, 2> tare_sum{Wrench::Zero(), Wrench::Zero()};
  int tare_n = 0;
  int contact_run = 0;
  double start_width = 0.0;
  double contact_width = 0.0;
  int slip_run = 0;

  // Steps.
  int steps_total = 0;
  double step_size = 0.0;
  double step_target = 0.0;
  double hold_sum = 0.0;
  int hold_n = 0;
  double force_cur = 0.0;
  double force_prev = 0.0;
  int pose_index = 0;
  int slide_index = 0;
  Stage after_grip = Stage::kLift;
  double grip_done_at = -1.0;

  // Gripper commands: the latest group's failures abort; the last command's completion is awaited.
  std::uint32_t next_id = 1;
  std::uint32_t group_first = 0;
  std::uint32_t awaited = 0;
  bool awaited_done = false;

  // Aborts.
  bool abort_requested = false;
  std::string abort_reason;  // from abort() / on_gripper_done, reserved
  std::string event_reason;  // moved into the abort event, reserved in start()

  Progress progress;
  RunOutcome outcome;
  int notified_step = -1;
  Stage notified_stage = Stage::kIdle;
  double notified_fraction = -1.0;
};

namespace {
// Samples a run may have: max_run_time at sample_period, and a margin.
std::size_t sample_capacity(const ExplorerOptions& o) {
  if (!(o.sample_period > 0.0) || !(o.max_run_time > 0.0)) {
    return 0;  // start() refuses such options
  }
  return static_cast<std::size_t>(std::ceil(o.max_run_time / o.sample_period)) + 16;
}
}  // namespace

Explorer::Explorer(const ExplorerOptions& options, GripperPort& gripper, RunSink& sink)
    : options_(options), gripper_(gripper), sink_(sink), state_(std::make_unique<State>()) {
  // The samples' storage for the longest run, reserved once here (start-up) and kept from run to
  // run: reserving its megabytes in start(), on the thread that answers FRI, under palpad's
  // mlockall (which faults every new page in at once) held that thread 3-7 ms between two cycles.
  trace_.samples.reserve(sample_capacity(options_));
  state_->abort_reason.reserve(kReasonCapacity);
  state_->progress.completed.reserve(kMaxPhases);
  state_->outcome.completed.reserve(kMaxPhases);
  state_->outcome.reason.reserve(kReasonCapacity);
}

Explorer::~Explorer() = default;

Status Explorer::start(const ExploreRequest& request) {
  State& s = *state_;
  if (s.running) {
    return fail("a run is already going on");
  }
  std::vector<Phase> phases = request.phases.empty() ? options_.phases : request.phases;
  std::string why;
  if (!valid_phase_list(phases, why)) {
    return fail(why);
  }
  const ExplorerOptions& o = options_;
  const double max_grip = o.limits.max_grip_force;
  const std::pair<const char*, double> forces[] = {{"rotate_grip_force", o.rotate_grip_force},
                                                   {"slide_grip_force", o.slide_grip_force},
                                                   {"squeeze_max_force", o.squeeze_max_force}};
  for (const auto& [name, value] : forces) {
    if (!(value <= max_grip) || !(value > o.contact_threshold)) {
      return fail(std::string(name) + " must lie above the contact threshold and not above limits.max_grip_force");
    }
  }
  if (!(o.sample_period > 0.0) || !(o.max_run_time > 0.0) || !(o.limits.joint_speed_limit > 0.0) ||
      o.slide_speeds.empty()) {
    return fail("explorer options: sample_period, max_run_time, joint_speed_limit must be positive and slide_speeds non-empty");
  }

  // Arm plan: everything that needs IK or the pose planner is made here, off the cycle.
  s.need_arm = has(phases, Phase::kRotate) || has(phases, Phase::kSlide);
  s.poses.clear();
  s.slide_ends.clear();
  s.plan_warnings.clear();
  if (s.need_arm) {
    if (!s.have_q) {
      return fail("no FRI state yet: the arm's joint positions are needed to plan the motions");
    }
    s.q_start = s.last_q;
    const double margin = o.poses.joint_margin;
    if (has(phases, Phase::kRotate)) {
      auto lift = translate_flange(s.q_start, Eigen::Vector3d(0.0, 0.0, o.lift_height), margin);
      if (!lift) {
        return fail("rotate: lifting the object is out of the arm's reach");
      }
      s.q_lift = *lift;
      auto plan = estimation::plan_rotate_poses(s.q_lift, o.rotation_flange_grasp, o.poses);
      if (!plan) {
        return fail("rotate: pose planning failed: " + plan.error().message);
      }
      if (plan->poses.size() < 2) {
        return fail("rotate: the pose planner gave fewer than two poses");
      }
      for (const auto& p : plan->poses) {
        s.poses.push_back(p.q);
      }
      s.plan_warnings = plan->warnings;
    }
    if (has(phases, Phase::kSlide)) {
      JointVector q = s.q_start;
      const Eigen::Vector3d y_grasp =
          estimation::grasp_rotation(s.q_start, o.rotation_flange_grasp).col(1);
      for (std::size_t i = 0; i < o.slide_speeds.size(); ++i) {
        const double speed = o.slide_speeds[i];
        if (!(speed > 0.0)) {
          return fail("slide: every slide speed must be positive");
        }
        // Along grasp −y first, then back: the fingers end near where they began.
        const double direction = i % 2 == 0 ? -1.0 : 1.0;
        auto end = translate_flange(q, direction * speed * o.slide_time * y_grasp, margin);
        if (!end) {
          return fail("slide: the motion is out of the arm's reach");
        }
        const double joint_speed = (*end - q).cwiseAbs().maxCoeff() / o.slide_time;
        if (joint_speed > o.limits.joint_speed_limit) {
          return fail("slide: a slide speed needs joint speeds above limits.joint_speed_limit");
        }
        s.slide_ends.push_back(*end);
        q = *end;
      }
    }
  }

  // The run's trace. Its samples go into the storage the constructor reserved for max_run_time, so
  // that cycle() never grows it; clear() keeps that storage.
  trace_.header = estimation::TraceHeader{};
  trace_.samples.clear();
  trace_.events.clear();
  trace_.header.d_offset = o.d_offset;
  trace_.header.label = request.label;
  trace_.header.rotation_flange_grasp = o.rotation_flange_grasp;
  if (!has(phases, Phase::kPadCalibration)) {
    trace_.header.pad = o.pad;
  }
  trace_.header.source = "palpad explorer";
  trace_.samples.reserve(sample_capacity(o));  // a no-op: the constructor reserved as much
  const std::size_t per_step_events = 4;
  trace_.events.reserve(64 + per_step_events * static_cast<std::size_t>(std::max(0, o.pad_steps) +
                                                                       std::max(0, o.squeeze_steps)) +
                        per_step_events * (s.poses.size() + s.slide_ends.size()));
  estimate_.reset();

  s.phases = std::move(phases);
  s.phase_index = 0;
  s.phase.reset();
  s.sampling = false;
  s.step = 0;
  s.clock_started = false;
  s.wait_since = -1.0;
  s.now = 0.0;
  s.have_prev = false;
  s.still_since = -1.0;
  s.tare = {Wrench::Zero(), Wrench::Zero()};
  s.slip_run = 0;
  s.abort_requested = false;
  s.abort_reason.clear();
  s.event_reason.reserve(kReasonCapacity);
  s.event_reason.clear();
  s.group_first = s.next_id;
  s.awaited = 0;
  s.awaited_done = false;
  s.progress = Progress{};
  s.progress.completed.reserve(kMaxPhases);
  s.progress.running = true;
  s.progress.phase_count = s.phases.size();
  s.outcome.status = RunStatus::kCompleted;
  s.outcome.reason.clear();
  s.outcome.completed.clear();
  s.outcome.t = 0.0;
  s.notified_step = -1;
  s.notified_stage = Stage::kIdle;
  s.notified_fraction = -1.0;
  s.stage = Stage::kWaitCommanding;
  s.running = true;
  return {};
}

void Explorer::abort(std::string_view reason) {
  State& s = *state_;
  if (!s.running || s.abort_requested) {
    return;
  }
  s.abort_requested = true;
  s.abort_reason.assign(reason.substr(0, kReasonCapacity));
}

void Explorer::on_gripper_done(std::uint32_t id, bool ok, std::string_view message) {
  State& s = *state_;
  if (!s.running) {
    return;
  }
  if (!ok && id >= s.group_first) {
    // A command of the current group failed (one superseded by a stop or a new target may fail
    // without harm).
    std::string reason = "gripper command failed: ";
    reason.append(message);
    abort(reason);
    return;
  }
  if (id == s.awaited) {
    s.awaited_done = true;
  }
}

bool Explorer::running() const { return state_->running; }

Progress Explorer::progress() const {
  Progress p = state_->progress;
  p.estimate = estimate_;
  return p;
}

Explorer::CompletedTraceView Explorer::completed_trace_view() const {
  CompletedTraceView v;
  v.header_ = trace_.header;
  v.events_ = trace_.events;
  v.done_ = state_->outcome.completed;
  v.samples_ = trace_.samples.data();
  v.count_ = trace_.samples.size();
  return v;
}

estimation::Trace Explorer::CompletedTraceView::build() const {
  estimation::Trace out;
  out.header = header_;
  // prefix[i]: how many kept samples come before sample i.
  std::vector<std::size_t> prefix(count_ + 1, 0);
  for (std::size_t i = 0; i < count_; ++i) {
    const bool keep = has(done_, samples_[i].phase);
    prefix[i + 1] = prefix[i] + (keep ? 1 : 0);
  }
  out.samples.reserve(prefix[count_]);
  for (std::size_t i = 0; i < count_; ++i) {
    if (prefix[i + 1] != prefix[i]) {
      out.samples.push_back(samples_[i]);
    }
  }
  for (const Event& e : events_) {
    if (e.phase && has(done_, *e.phase) && e.kind != EventKind::kAbort) {
      Event copy = e;
      copy.sample_index = prefix[std::min(e.sample_index, count_)];
      out.events.push_back(copy);
    }
  }
  return out;
}

estimation::Trace Explorer::completed_trace() const { return completed_trace_view().build(); }

estimation::Estimate Explorer::estimate(const estimation::Trace& trace, const ExplorerOptions& options,
                                        const std::string& name) {
  estimation::EstimationOptions e = options.estimation;
  e.contact_threshold = options.contact_threshold;
  return estimation::estimate_trace(trace, name, e);
}

void Explorer::set_estimate(estimation::Estimate estimate) {
  estimate_ = std::move(estimate);
  state_->progress.estimate.reset();
}

estimation::Estimate Explorer::estimate_now() {
  estimation::Estimate e = estimate(completed_trace(), options_, trace_.header.label.value_or("run"));
  for (const auto& w : state_->plan_warnings) {
    e.warnings.push_back("pose planner: " + w);
  }
  set_estimate(e);
  return e;
}

// ---------------------------------------------------------------------------------------------
// The cycle. Everything below runs on the FRI receive path: no allocation (the trace, the event
// strings and the progress lists are reserved in start()), no throw, no formatting.

namespace {

double normal_force(const Wrench& w, const Wrench& tare) { return -(w(2) - tare(2)); }

}  // namespace

class Explorer::Cycle {
 public:
  Cycle(Explorer& e, const CycleInput& in) : e_(e), s_(*e.state_), o_(e.options_), in_(in) {}

  CycleOutput run() noexcept;

 private:
  const char* safety_check() noexcept;
  void step_stage() noexcept;
  void enter(Stage stage) noexcept {
    s_.stage = stage;
    s_.stage_t0 = s_.now;
    s_.still_since = -1.0;
  }
  double in_stage() const noexcept { return s_.now - s_.stage_t0; }

  std::uint32_t send(GripperCommandKind kind, double width, double speed, double force,
                     bool new_group) noexcept {
    const std::uint32_t id = s_.next_id++;
    if (new_group) {
      s_.group_first = id;
    }
    s_.awaited = id;
    s_.awaited_done = false;
    GripperCommand c;
    c.id = id;
    c.kind = kind;
    c.width = width;
    c.speed = speed;
    c.force = force;
    e_.gripper_.command(c);
    return id;
  }

  void event(EventKind kind, std::optional<double> width = std::nullopt) noexcept {
    Event ev;
    ev.t = s_.now;
    ev.kind = kind;
    ev.phase = s_.phase;
    ev.step = s_.step;
    ev.width = width;
    ev.sample_index = e_.trace_.samples.size();
    push_event(std::move(ev));
  }
  void push_event(Event&& ev) noexcept {
    if (e_.trace_.events.size() < e_.trace_.events.capacity()) {
      e_.trace_.events.push_back(std::move(ev));
      e_.sink_.event(e_.trace_.events.back());
    } else {
      e_.sink_.event(ev);
    }
  }

  void sample() noexcept;
  double grip_measure() const noexcept {
    const double f1 = normal_force(in_.fingers[0].wrench, s_.tare[0]);
    const double f2 = normal_force(in_.fingers[1].wrench, s_.tare[1]);
    return std::max({in_.gripper.force, f1, f2});
  }
  double mean_normal() const noexcept {
    return 0.5 * (normal_force(in_.fingers[0].wrench, s_.tare[0]) +
                  normal_force(in_.fingers[1].wrench, s_.tare[1]));
  }
  // The arm stands at the motion's end and has stood still there for pose_settle_time.
  bool arm_settled() noexcept {
    const bool there = s_.motion.done(s_.now) &&
                       (in_.q - s_.motion.to).cwiseAbs().maxCoeff() < o_.pose_tolerance &&
                       joint_speed_ < o_.pose_settle_speed;
    if (!there) {
      s_.still_since = -1.0;
      return false;
    }
    if (s_.still_since < 0.0) {
      s_.still_since = s_.now;
    }
    return s_.now - s_.still_since >= o_.pose_settle_time;
  }
  bool motion_late() const noexcept {
    return s_.now > s_.motion.t0 + s_.motion.duration + o_.motion_timeout;
  }
  void move_arm(const JointVector& to, Profile profile, double duration = -1.0) noexcept {
    s_.motion = plan_joint_motion(s_.target, to, s_.now, o_.limits.joint_speed_limit, profile);
    if (duration > s_.motion.duration) {
      s_.motion.duration = duration;
    }
  }

  void begin_phase() noexcept;  // prepares phases[phase_index]
  void start_sampling() noexcept {
    s_.sampling = true;
    s_.step = 0;
    event(EventKind::kPhaseStart);
    s_.next_sample = s_.now;
  }
  void end_phase() noexcept;
  void start_step(int index) noexcept;
  void complete_run() noexcept;
  void do_abort(std::string_view reason) noexcept;
  double fraction() const noexcept;
  void notify() noexcept;

  Explorer& e_;
  State& s_;
  const ExplorerOptions& o_;
  const CycleInput& in_;
  double joint_speed_ = 0.0;
  bool finished_ = false;
};

CycleOutput Explorer::cycle(const CycleInput& input) noexcept { return Cycle(*this, input).run(); }

CycleOutput Explorer::Cycle::run() noexcept {
  // Joint speed and the fingers' velocity from the measured joints, every cycle.
  const estimation::Pose flange = estimation::flange_pose(in_.q);
  if (s_.have_prev && in_.t > s_.prev_t) {
    const double dt = in_.t - s_.prev_t;
    joint_speed_ = ((in_.q - s_.prev_q) / dt).cwiseAbs().maxCoeff();
    s_.velocity_grasp = in_.rotation_base_grasp.transpose() * (flange.position - s_.prev_flange) / dt;
  }
  s_.prev_q = in_.q;
  s_.prev_t = in_.t;
  s_.prev_flange = flange.position;
  s_.have_prev = true;
  s_.have_q = true;
  s_.last_q = in_.q;
  s_.last_t = in_.t;

  CycleOutput out;
  if (!s_.running) {
    if (s_.hold && in_.commanding) {
      out.joint_target = *s_.hold;
    }
    return out;
  }

  if (s_.stage == Stage::kWaitCommanding) {
    if (s_.wait_since < 0.0) {
      s_.wait_since = in_.t;
    }
    if (s_.abort_requested) {
      do_abort(s_.abort_reason);
      return out;
    }
    if (!in_.commanding) {
      if (in_.t - s_.wait_since > o_.start_timeout) {
        do_abort("FRI not commanding: the run could not begin");
      }
      return out;
    }
    s_.clock_started = true;
    s_.t0 = in_.t;
    s_.now = 0.0;
    s_.target = in_.q;
    s_.motion = plan_joint_motion(in_.q, in_.q, 0.0, 1.0, Profile::kSmooth);
    s_.start_width = in_.gripper.width;
    if (s_.need_arm && (in_.q - s_.q_start).cwiseAbs().maxCoeff() > o_.pose_tolerance) {
      do_abort("the arm moved between start() and the run's first cycle");
      out.joint_target = in_.q;
      return out;
    }
    begin_phase();
  } else {
    s_.now = in_.t - s_.t0;
  }

  if (const char* reason = safety_check()) {
    do_abort(reason);
  } else if (s_.abort_requested) {
    do_abort(s_.abort_reason);
  } else {
    step_stage();
  }
  if (finished_) {
    out.joint_target = s_.hold;
    return out;
  }
  if (s_.sampling && s_.now + 1e-9 >= s_.next_sample) {
    sample();
    if (finished_) {
      out.joint_target = s_.hold;
      return out;
    }
    s_.next_sample += o_.sample_period;
    if (s_.next_sample < s_.now) {
      s_.next_sample = s_.now + o_.sample_period;
    }
  }
  notify();
  out.joint_target = s_.target;
  return out;
}

const char* Explorer::Cycle::safety_check() noexcept {
  if (!in_.commanding) {
    return "FRI commanding lost (session not COMMANDING_ACTIVE or quality below the minimum)";
  }
  if (!in_.gripper.connected) {
    return "gripper disconnected";
  }
  if (in_.gripper.fault) {
    return "gripper fault";
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const FingerInput& f = in_.fingers[i];
    if (!f.ok) {
      return kFingerSilent[i];
    }
    if (!(f.age <= o_.limits.max_finger_age)) {
      return kFingerOld[i];
    }
    if (!f.wrench.allFinite() || f.wrench.head<3>().norm() > o_.limits.max_force) {
      return kFingerForce[i];
    }
    if (f.wrench.tail<3>().norm() > o_.limits.max_torque) {
      return kFingerTorque[i];
    }
  }
  if (grip_measure() > o_.limits.max_grip_force) {
    return "grip force above limits.max_grip_force";
  }
  if (!in_.q.allFinite()) {
    return "measured joint positions not finite";
  }
  if (s_.now > o_.max_run_time) {
    return "the run took longer than max_run_time";
  }
  // Rotational slip while the object is carried: the grasp-line moment (sensor 2's z is turned by
  // R_s2→g = diag(−1, 1, −1), physics.md §1) at the pads' torsional capacity.
  const bool carried = s_.stage == Stage::kPoseMove || s_.stage == Stage::kPoseHold;
  if (carried) {
    const Wrench w1 = in_.fingers[0].wrench - s_.tare[0];
    const Wrench w2 = in_.fingers[1].wrench - s_.tare[1];
    const double grasp_moment = w1(5) - w2(5);
    // The grip the pads feel: the fingertips' tared normal force (the gripper's own force reading
    // may lag or read the motor alone while it holds still).
    const double grip = std::max(in_.gripper.force, mean_normal());
    const double capacity = 2.0 * o_.torsion_coefficient * std::max(0.0, grip);
    s_.slip_run = std::abs(grasp_moment) >= o_.slip_fraction * capacity ? s_.slip_run + 1 : 0;
    if (s_.slip_run >= o_.slip_cycles) {
      return "rotational slip: the moment about the grasp line reached the pads' torsional friction";
    }
  } else {
    s_.slip_run = 0;
  }
  return nullptr;
}

void Explorer::Cycle::begin_phase() noexcept {
  if (s_.phase_index >= s_.phases.size()) {
    complete_run();
    return;
  }
  const Phase p = s_.phases[s_.phase_index];
  s_.phase = p;
  s_.step = 0;
  s_.progress.phase = p;
  s_.progress.phase_index = s_.phase_index;
  const double closing_limit = std::min(o_.squeeze_max_force, o_.limits.max_grip_force);
  switch (p) {
    case Phase::kPadCalibration:
    case Phase::kContact:
      start_sampling();
      s_.tare_sum = {Wrench::Zero(), Wrench::Zero()};
      s_.tare_n = 0;
      s_.hold_sum = 0.0;
      enter(Stage::kTare);
      break;
    case Phase::kRotate:
      send(GripperCommandKind::kGrasp, s_.contact_width, o_.step_speed, o_.rotate_grip_force, true);
      s_.after_grip = Stage::kLift;
      s_.grip_done_at = -1.0;
      enter(Stage::kGrip);
      break;
    case Phase::kSqueeze:
      start_sampling();
      send(GripperCommandKind::kSetForceLimit, 0.0, 0.0, closing_limit, true);
      s_.steps_total = o_.squeeze_steps;
      s_.step_size = o_.squeeze_step;
      start_step(0);
      break;
    case Phase::kSlide:
      send(GripperCommandKind::kMove, s_.contact_width + o_.slide_open_margin, o_.step_speed, 0.0, true);
      enter(Stage::kSlideOpen);
      break;
  }
}

void Explorer::Cycle::start_step(int index) noexcept {
  s_.step = index;
  s_.step_target = std::max(0.0, s_.contact_width - s_.step_size * index);
  send(GripperCommandKind::kMove, s_.step_target, o_.step_speed, 0.0, index != 0);
  enter(Stage::kStepMove);
}

void Explorer::Cycle::end_phase() noexcept {
  const Phase p = *s_.phase;
  event(EventKind::kPhaseEnd);
  s_.sampling = false;
  s_.progress.completed.push_back(p);
  s_.outcome.completed.push_back(p);
  e_.sink_.phase_ended(p);
  switch (p) {
    case Phase::kRotate:
      move_arm(s_.q_start, Profile::kSmooth);
      enter(Stage::kPutDown);
      return;
    case Phase::kSlide:
      send(GripperCommandKind::kRelease, std::max(s_.start_width, s_.contact_width), o_.open_speed, 0.0,
           true);
      move_arm(s_.q_start, Profile::kSmooth);
      enter(Stage::kSlideReturn);
      return;
    default:
      ++s_.phase_index;
      begin_phase();
      return;
  }
}

void Explorer::Cycle::step_stage() noexcept {
  const double closing_limit = std::min(o_.squeeze_max_force, o_.limits.max_grip_force);
  switch (s_.stage) {
    case Stage::kIdle:
    case Stage::kWaitCommanding:
      return;

    case Stage::kTare:
      s_.tare_sum[0] += in_.fingers[0].wrench;
      s_.tare_sum[1] += in_.fingers[1].wrench;
      s_.hold_sum += in_.gripper.force;
      ++s_.tare_n;
      if (in_stage() >= o_.tare_time && s_.tare_n > 0) {
        // The gripper's own reading is noisy (tens of mN): its mean tells whether the fingers
        // already touch something, which would make the tare wrong.
        if (s_.hold_sum / s_.tare_n > o_.contact_threshold) {
          do_abort("the fingers are not free at the start (grip force above the contact threshold)");
          return;
        }
        s_.tare[0] = s_.tare_sum[0] / s_.tare_n;
        s_.tare[1] = s_.tare_sum[1] / s_.tare_n;
        s_.contact_run = 0;
        send(GripperCommandKind::kSetForceLimit, 0.0, 0.0, closing_limit, true);
        send(GripperCommandKind::kMove, 0.0, o_.approach_speed, 0.0, false);
        enter(Stage::kApproach);
      }
      return;

    case Stage::kApproach:
      s_.contact_run = mean_normal() > o_.contact_threshold ? s_.contact_run + 1 : 0;
      if (s_.contact_run >= o_.contact_samples) {
        send(GripperCommandKind::kStop, 0.0, 0.0, 0.0, true);
        s_.contact_width = in_.gripper.width;
        event(EventKind::kContact, s_.contact_width);
        enter(Stage::kContactHold);
      } else if (s_.awaited_done) {
        do_abort("the gripper closed without touching an object");
      } else if (in_stage() > o_.approach_timeout) {
        do_abort("no contact within approach_timeout");
      }
      return;

    case Stage::kContactHold:
      if (in_stage() >= o_.contact_hold) {
        if (*s_.phase == Phase::kPadCalibration) {
          s_.steps_total = o_.pad_steps;
          s_.step_size = o_.pad_step;
          s_.force_cur = mean_normal();
          s_.force_prev = s_.force_cur;
          if (s_.steps_total > 0) {
            start_step(1);
          } else {
            end_phase();
          }
        } else {
          end_phase();
        }
      }
      return;

    case Stage::kStepMove:
      if (s_.awaited_done) {
        enter(Stage::kStepSettle);
      } else if (in_stage() > o_.step_timeout) {
        do_abort("gripper step did not complete within step_timeout");
      }
      return;

    case Stage::kStepSettle:
      if (in_stage() >= o_.step_settle) {
        event(EventKind::kSettled);
        s_.hold_sum = 0.0;
        s_.hold_n = 0;
        enter(Stage::kStepHold);
      }
      return;

    case Stage::kStepHold:
      s_.hold_sum += mean_normal();
      ++s_.hold_n;
      if (in_stage() >= o_.step_hold) {
        const double mean = s_.hold_sum / std::max(1, s_.hold_n);
        s_.force_prev = s_.step == 0 ? mean : s_.force_cur;
        s_.force_cur = mean;
        // The next step is not made when its force, extrapolated from the last increase with a
        // margin for the pads' stiffening, would pass squeeze_max_force.
        const double next = s_.force_cur + 1.5 * std::max(0.0, s_.force_cur - s_.force_prev);
        if (s_.step >= s_.steps_total || next > closing_limit) {
          end_phase();
        } else {
          start_step(s_.step + 1);
        }
      }
      return;

    case Stage::kSlideOpen:
      if (s_.awaited_done) {
        send(GripperCommandKind::kGrasp, s_.contact_width, o_.step_speed, o_.slide_grip_force, true);
        s_.after_grip = Stage::kSlideSettle;
        s_.grip_done_at = -1.0;
        enter(Stage::kGrip);
      } else if (in_stage() > o_.step_timeout) {
        do_abort("the gripper did not open before the slide within step_timeout");
      }
      return;

    case Stage::kGrip:
      if (s_.awaited_done && s_.grip_done_at < 0.0) {
        s_.grip_done_at = s_.now;
      }
      if (s_.grip_done_at >= 0.0 && s_.now - s_.grip_done_at >= o_.grip_settle) {
        if (s_.after_grip == Stage::kLift) {
          move_arm(s_.q_lift, Profile::kSmooth, o_.lift_height / o_.lift_speed);
          enter(Stage::kLift);
        } else {
          start_sampling();
          enter(Stage::kSlideSettle);
        }
      } else if (in_stage() > o_.grip_timeout + o_.grip_settle) {
        do_abort("gripper grasp did not complete within grip_timeout");
      }
      return;

    case Stage::kLift:
      s_.target = s_.motion.at(s_.now);
      if (arm_settled()) {
        start_sampling();
        s_.pose_index = 0;
        s_.step = 0;
        move_arm(s_.poses[0], Profile::kSmooth);
        enter(Stage::kPoseMove);
      } else if (motion_late()) {
        do_abort("the arm did not reach the lift pose");
      }
      return;

    case Stage::kPoseMove:
      s_.target = s_.motion.at(s_.now);
      if (arm_settled()) {
        event(EventKind::kSettled);
        enter(Stage::kPoseHold);
      } else if (motion_late()) {
        do_abort("the arm did not reach a rotate pose");
      }
      return;

    case Stage::kPoseHold:
      if (in_stage() >= o_.pose_hold) {
        ++s_.pose_index;
        if (static_cast<std::size_t>(s_.pose_index) >= s_.poses.size()) {
          end_phase();
        } else {
          s_.step = s_.pose_index;
          move_arm(s_.poses[static_cast<std::size_t>(s_.pose_index)], Profile::kSmooth);
          enter(Stage::kPoseMove);
        }
      }
      return;

    case Stage::kPutDown:
      s_.target = s_.motion.at(s_.now);
      if (arm_settled()) {
        ++s_.phase_index;
        begin_phase();
      } else if (motion_late()) {
        do_abort("the arm did not put the object down");
      }
      return;

    case Stage::kSlideSettle:
      if (in_stage() >= o_.slide_settle) {
        s_.slide_index = 0;
        s_.step = 0;
        move_arm(s_.slide_ends[0], Profile::kLinear, o_.slide_time);
        enter(Stage::kSlideMove);
      }
      return;

    case Stage::kSlideMove:
      s_.target = s_.motion.at(s_.now);
      if (s_.motion.done(s_.now)) {
        enter(Stage::kSlideStop);
      }
      return;

    case Stage::kSlideStop:
      if (arm_settled()) {
        event(EventKind::kStop);
        enter(Stage::kSlideHold);
      } else if (motion_late()) {
        do_abort("the arm did not stop after a slide");
      }
      return;

    case Stage::kSlideHold:
      if (in_stage() >= o_.slide_hold) {
        ++s_.slide_index;
        if (static_cast<std::size_t>(s_.slide_index) >= s_.slide_ends.size()) {
          end_phase();
        } else {
          s_.step = s_.slide_index;
          move_arm(s_.slide_ends[static_cast<std::size_t>(s_.slide_index)], Profile::kLinear,
                   o_.slide_time);
          enter(Stage::kSlideMove);
        }
      }
      return;

    case Stage::kSlideReturn:
      s_.target = s_.motion.at(s_.now);
      if (arm_settled()) {
        ++s_.phase_index;
        begin_phase();
      } else if (motion_late()) {
        do_abort("the arm did not return after the slide");
      }
      return;
  }
}

void Explorer::Cycle::sample() noexcept {
  if (e_.trace_.samples.size() >= e_.trace_.samples.capacity()) {
    do_abort("the trace is full: the run took longer than max_run_time");
    return;
  }
  estimation::Sample& smp = e_.trace_.samples.emplace_back();
  smp.t = s_.now;
  smp.phase = *s_.phase;
  smp.step = s_.step;
  smp.rotation = in_.rotation_base_grasp;
  smp.q = in_.q;
  smp.width = in_.gripper.width;
  smp.grip = in_.gripper.force;
  smp.f1 = in_.fingers[0].wrench;
  smp.f2 = in_.fingers[1].wrench;
  if (smp.phase == Phase::kSlide) {
    smp.v = s_.velocity_grasp;
  }
  e_.sink_.sample(smp);
}

void Explorer::Cycle::complete_run() noexcept {
  send(GripperCommandKind::kRelease, std::max(s_.start_width, s_.contact_width), o_.open_speed, 0.0, true);
  s_.hold = s_.target;
  s_.running = false;
  s_.stage = Stage::kIdle;
  s_.sampling = false;
  s_.phase.reset();
  s_.progress.running = false;
  s_.progress.phase.reset();
  s_.progress.fraction = 1.0;
  s_.outcome.status = RunStatus::kCompleted;
  s_.outcome.t = s_.now;
  e_.sink_.progress(s_.progress);
  e_.sink_.finished(s_.outcome);
  finished_ = true;
}

void Explorer::Cycle::do_abort(std::string_view reason) noexcept {
  // Copy first: `reason` may be s_.abort_reason itself.
  s_.outcome.reason.assign(reason.substr(0, std::min(reason.size(), s_.outcome.reason.capacity())));
  s_.event_reason.assign(s_.outcome.reason.data(),
                         std::min(s_.outcome.reason.size(), s_.event_reason.capacity()));
  Event ev;
  ev.t = s_.now;
  ev.kind = EventKind::kAbort;
  ev.phase = s_.phase;
  ev.step = s_.phase ? std::optional<int>(s_.step) : std::nullopt;
  ev.reason = std::move(s_.event_reason);
  ev.sample_index = e_.trace_.samples.size();
  push_event(std::move(ev));

  if (o_.on_abort == AbortGripper::kOpen) {
    send(GripperCommandKind::kRelease, std::max(s_.start_width, in_.gripper.width), o_.open_speed, 0.0,
         true);
  } else {
    send(GripperCommandKind::kStop, 0.0, 0.0, 0.0, true);
  }
  s_.hold = in_.q;  // stop the arm where it is, this cycle
  s_.target = in_.q;
  s_.running = false;
  s_.stage = Stage::kIdle;
  s_.sampling = false;
  s_.progress.running = false;
  s_.outcome.status = RunStatus::kAborted;
  s_.outcome.t = s_.now;
  s_.abort_requested = false;
  e_.sink_.progress(s_.progress);
  e_.sink_.finished(s_.outcome);
  finished_ = true;
}

double Explorer::Cycle::fraction() const noexcept {
  if (s_.phases.empty()) {
    return 0.0;
  }
  double within = 0.0;
  const auto part = [](int done, std::size_t total) {
    return total == 0 ? 1.0 : std::clamp(static_cast<double>(done) / static_cast<double>(total), 0.0, 1.0);
  };
  switch (s_.stage) {
    case Stage::kTare:
      within = 0.1;
      break;
    case Stage::kApproach:
      within = 0.3;
      break;
    case Stage::kContactHold:
      within = 0.5;
      break;
    case Stage::kStepMove:
    case Stage::kStepSettle:
    case Stage::kStepHold:
      within = part(s_.step, static_cast<std::size_t>(std::max(1, s_.steps_total)) + 1);
      break;
    case Stage::kSlideOpen:
    case Stage::kGrip:
      within = 0.05;
      break;
    case Stage::kLift:
      within = 0.1;
      break;
    case Stage::kPoseMove:
    case Stage::kPoseHold:
      within = 0.1 + 0.8 * part(s_.pose_index, s_.poses.size());
      break;
    case Stage::kPutDown:
    case Stage::kSlideReturn:
      within = 0.95;
      break;
    case Stage::kSlideSettle:
      within = 0.1;
      break;
    case Stage::kSlideMove:
    case Stage::kSlideStop:
    case Stage::kSlideHold:
      within = 0.1 + 0.8 * part(s_.slide_index, s_.slide_ends.size());
      break;
    case Stage::kIdle:
    case Stage::kWaitCommanding:
      within = 0.0;
      break;
  }
  return std::clamp((static_cast<double>(s_.phase_index) + within) / static_cast<double>(s_.phases.size()),
                    0.0, 1.0);
}

void Explorer::Cycle::notify() noexcept {
  s_.progress.step = s_.step;
  s_.progress.fraction = fraction();
  if (s_.stage != s_.notified_stage || s_.step != s_.notified_step ||
      std::abs(s_.progress.fraction - s_.notified_fraction) >= 0.01) {
    s_.notified_stage = s_.stage;
    s_.notified_step = s_.step;
    s_.notified_fraction = s_.progress.fraction;
    e_.sink_.progress(s_.progress);
  }
}

}  // namespace palpa::daemon::explorer
