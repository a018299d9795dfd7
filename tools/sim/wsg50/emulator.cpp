#include "tools/sim/wsg50/emulator.hpp"

#include "drivers/transport/tcp_congestion.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "palpa/errno_text.hpp"

namespace palpa::sim {

using namespace palpa::wsg50;
namespace ip = asio::ip;

namespace {
constexpr double kMm = 1e-3;
}  // namespace

// One client of the emulated gripper: a TCP connection, or the UDP peer.
struct Peer : std::enable_shared_from_this<Peer> {
  struct Subscription {
    std::unique_ptr<SimTimer> timer;
    std::uint16_t period_ms = 0;
    bool on_change_only = false;
    std::vector<std::uint8_t> last_payload;
    double next = 0.0;  // simulated seconds
  };

  explicit Peer(std::size_t max_payload) : parser(max_payload) {}
  virtual ~Peer() = default;
  virtual void send(std::vector<std::uint8_t> frame) = 0;
  virtual void close() = 0;
  virtual bool is_tcp() const = 0;

  void cancel_subscriptions() {
    for (auto& [id, sub] : subscriptions) {
      sub.timer->cancel();
    }
    subscriptions.clear();
  }

  StreamParser parser;
  std::map<std::uint8_t, Subscription> subscriptions;
  bool announced_disconnect = false;
};

struct Wsg50Emulator::Impl : std::enable_shared_from_this<Impl> {
  struct Motion {
    CommandId id{};
    MotionKind kind{};
    std::weak_ptr<Peer> peer;
    bool answer = true;  // false for script goals: they get no final response
  };

  Impl(asio::io_context& io_context, Wsg50EmulatorConfig emulator_config,
       std::unique_ptr<FingerModel> finger_model, std::shared_ptr<SimClock> sim_clock)
      : io(io_context),
        config(std::move(emulator_config)),
        model(finger_model ? std::move(finger_model) : std::make_unique<KinematicFingerModel>()),
        clock(sim_clock ? std::move(sim_clock) : std::make_shared<ScaledSteadyClock>(io_context)),
        acceptor(io_context),
        udp_socket(io_context),
        motion_timer(clock->make_timer()),
        script_timer(clock->make_timer()),
        referenced(config.start_referenced),
        force_limit(config.force_limit),
        acceleration(config.acceleration) {
    last_time = clock->now();
  }

  // --- time and model -----------------------------------------------------------------------
  void advance() {
    const double t = clock->now();
    if (t > last_time) {
      model->advance(t - last_time);
      last_time = t;
    }
  }

  SystemState state_flags() const {
    SystemState s;
    const bool moving = motion.has_value();
    s.set(StateFlag::kReferenced, referenced);
    s.set(StateFlag::kMoving, moving);
    s.set(StateFlag::kBlockedMinus, blocked);
    s.set(StateFlag::kAxisStopped, axis_stopped);
    s.set(StateFlag::kTargetPosReached, target_reached);
    s.set(StateFlag::kOverdriveMode, overdrive);
    s.set(StateFlag::kFastStop, fast_stop);
    s.set(StateFlag::kCmdFailure, command_failed);
    s.set(StateFlag::kScriptRunning, config.script != ScriptLayout::kNone);
    return s;
  }

  // --- sending --------------------------------------------------------------------------------
  void send(Peer& peer, std::uint8_t id, StatusCode status, const ResponseData& data = {}) {
    auto frame = encode_frame(id, response_payload(status, data));
    if (tap) {
      tap(transport::Direction::kSent, frame, transport::Clock::now());
    }
    peer.send(std::move(frame));
  }
  void send(Peer& peer, CommandId id, StatusCode status, const ResponseData& data = {}) {
    send(peer, static_cast<std::uint8_t>(id), status, data);
  }

  // --- motion ---------------------------------------------------------------------------------
  void finish_motion(StatusCode status) {
    if (!motion) {
      return;
    }
    const Motion m = *motion;
    motion.reset();
    motion_timer->cancel();
    command_failed = status != StatusCode::kSuccess;
    if (m.answer) {
      if (auto p = m.peer.lock()) {
        send(*p, m.id, status);
      }
    }
  }

  void abort_motion() {
    if (motion) {
      advance();
      model->halt();
      axis_stopped = true;
      if (grasp_state == GraspingState::kGrasping || grasp_state == GraspingState::kReleasing ||
          grasp_state == GraspingState::kPositioning) {
        grasp_state = GraspingState::kIdle;
      }
      finish_motion(StatusCode::kCmdAborted);
    }
  }

  void schedule_motion_tick() {
    motion_timer->start(clock->now() + config.motion_tick,
                        [self = shared_from_this()] { self->motion_tick(); });
  }

  void motion_tick() {
    if (!motion) {
      return;
    }
    advance();
    const MotionOutcome outcome = model->outcome();
    if (outcome == MotionOutcome::kRunning) {
      schedule_motion_tick();
      return;
    }
    const MotionKind kind = motion->kind;
    StatusCode status = StatusCode::kSuccess;
    switch (outcome) {
      case MotionOutcome::kReached:
        target_reached = true;
        if (kind == MotionKind::kHoming) {
          referenced = true;
        }
        if (kind == MotionKind::kRelease || kind == MotionKind::kPosition) {
          grasp_state = GraspingState::kIdle;
        }
        break;
      case MotionOutcome::kBlocked:
        blocked = true;
        status = StatusCode::kAxisBlocked;
        grasp_state = GraspingState::kIdle;
        break;
      case MotionOutcome::kGripped:
        grasp_state = GraspingState::kHolding;
        ++stats.total_grasps;
        break;
      case MotionOutcome::kNoPart:
        grasp_state = GraspingState::kNoPartFound;
        ++stats.total_grasps;
        ++stats.no_part;
        status = StatusCode::kCmdFailed;  // MBJ: grasp can end with 18
        break;
      case MotionOutcome::kIdle:
      case MotionOutcome::kRunning:
        status = StatusCode::kCmdAborted;
        break;
    }
    finish_motion(status);
  }

  // Checks of §1.3 / §5, then E_CMD_PENDING and the motion starts.
  void start_motion(Peer& peer, CommandId id, MotionGoal goal, bool answer = true) {
    if (fast_stop) {
      send(peer, id, StatusCode::kAccessDenied);
      return;
    }
    if (!referenced && goal.kind != MotionKind::kHoming) {
      send(peer, id, StatusCode::kNotInitialized);
      return;
    }
    if (motion && answer) {
      send(peer, id, StatusCode::kAlreadyRunning);
      return;
    }
    advance();
    if (motion) {  // a script goal replaces the running one (NALT cmd_measure.lua: stop, then move)
      abort_motion();
    }
    goal.acceleration = acceleration;
    goal.force_limit = force_limit;
    blocked = axis_stopped = target_reached = false;
    model->start(goal);
    motion = Motion{id, goal.kind, peer.weak_from_this(), answer};
    if (answer) {
      send(peer, id, StatusCode::kCmdPending);
    }
    schedule_motion_tick();
  }

  double clamp_speed(float speed_mm_s) const {
    return std::clamp(static_cast<double>(std::abs(speed_mm_s)),
                      static_cast<double>(config.limits.min_speed_mm_s),
                      static_cast<double>(config.limits.max_speed_mm_s)) *
           kMm;
  }

  // --- auto-updates ---------------------------------------------------------------------------
  ResponseData sample(CommandId id) {
    advance();
    const FingerReading r = model->reading();
    switch (id) {
      case CommandId::kGetSystemState:
        return state_flags();
      case CommandId::kGetGraspingState:
        return grasp_state;
      case CommandId::kGetOpeningWidth:
        return static_cast<float>(r.width / kMm);
      case CommandId::kGetSpeed:
        return static_cast<float>(r.speed / kMm);
      case CommandId::kGetForce:
        return static_cast<float>(r.force);
      default:
        return {};
    }
  }

  void poll(Peer& peer, CommandId id, const AutoUpdate& update) {
    const auto raw = static_cast<std::uint8_t>(id);
    if (auto it = peer.subscriptions.find(raw); it != peer.subscriptions.end()) {
      it->second.timer->cancel();
      peer.subscriptions.erase(it);
    }
    if (update.enable && update.period_ms == 0) {
      send(peer, id, StatusCode::kInvalidParameter);
      return;
    }
    const ResponseData data = sample(id);
    send(peer, id, StatusCode::kSuccess, data);  // §5: the answer to enabling is the first update
    if (!update.enable) {
      return;
    }
    auto& sub = peer.subscriptions[raw];
    sub.timer = clock->make_timer();
    sub.period_ms = update.period_ms;
    sub.on_change_only = update.on_change_only;
    sub.last_payload = response_payload(StatusCode::kSuccess, data);
    // Updates on a grid of whole periods of the gripper's time, not from the request: the manual
    // does not say which, and on the grid a lockstep world sends them at the same moments however
    // many ticks the request took to arrive (docs/sim.md "--lockstep").
    const double period = sub.period_ms * 1e-3;
    sub.next = std::floor(clock->now() / period) * period;
    arm(peer, raw);
  }

  void arm(Peer& peer, std::uint8_t raw) {
    auto& sub = peer.subscriptions.at(raw);
    sub.next += sub.period_ms * 1e-3;
    sub.timer->start(sub.next, [self = shared_from_this(), weak = peer.weak_from_this(), raw] {
      auto p = weak.lock();
      if (!p || !p->subscriptions.contains(raw)) {
        return;
      }
      self->update_tick(*p, raw);
    });
  }

  void update_tick(Peer& peer, std::uint8_t raw) {
    auto& sub = peer.subscriptions.at(raw);
    auto payload = response_payload(StatusCode::kSuccess, sample(static_cast<CommandId>(raw)));
    if (!sub.on_change_only || payload != sub.last_payload) {
      auto frame = encode_frame(raw, payload);
      if (tap) {
        tap(transport::Direction::kSent, frame, transport::Clock::now());
      }
      peer.send(std::move(frame));
      sub.last_payload = std::move(payload);
    }
    arm(peer, raw);
  }

  // --- requests -------------------------------------------------------------------------------
  void on_bytes(Peer& peer, std::span<const std::uint8_t> bytes) {
    if (tap) {
      tap(transport::Direction::kReceived, bytes, transport::Clock::now());
    }
    if (config.defer_input) {
      config.defer_input([self = shared_from_this(), p = peer.shared_from_this(),
                          copy = std::vector<std::uint8_t>(bytes.begin(), bytes.end())] {
        self->serve_bytes(*p, copy);
      });
      return;
    }
    serve_bytes(peer, bytes);
  }

  void serve_bytes(Peer& peer, std::span<const std::uint8_t> bytes) {
    peer.parser.feed(bytes);
    while (auto r = peer.parser.next()) {
      if (!r->ok()) {
        const StreamError& e = r->error();
        if (e.code == StreamErrc::kBadCrc) {
          ++checksum_errors;
          send(peer, e.id, StatusCode::kChecksumError);  // §5: under the received id
        } else {
          send(peer, e.id, StatusCode::kCmdFormatError);
        }
        continue;
      }
      auto request = decode_request(r->value());
      if (!request) {
        send(peer, r->value().id, request.error().status());
        continue;
      }
      handle(peer, *request);
    }
  }

  void handle(Peer& peer, const Request& request) {
    std::visit([&](const auto& r) { on(peer, r); }, request);
  }

  template <class T>
  void on(Peer& peer, const T& r) {
    using wsg50::CommandId;
    constexpr CommandId kId = T::kId;
    if constexpr (std::is_same_v<T, req::Loop>) {
      send(peer, kId, StatusCode::kSuccess, Bytes{r.data});
    } else if constexpr (std::is_same_v<T, req::Disconnect>) {
      peer.announced_disconnect = true;
      abort_motion();  // §1.7: aborts any motion
      send(peer, kId, StatusCode::kSuccess);
    } else if constexpr (std::is_same_v<T, req::Homing>) {
      const auto dir = static_cast<std::uint8_t>(r.direction);
      if (dir > 2) {
        send(peer, kId, StatusCode::kInvalidParameter);
        return;
      }
      MotionGoal g{MotionKind::kHoming, dir == 2 ? 0.0 : model->stroke(), 0.05, 0, 0};
      start_motion(peer, kId, g);
    } else if constexpr (std::is_same_v<T, req::Move>) {
      advance();
      const double base = r.relative ? model->reading().width : 0.0;
      const double target = base + static_cast<double>(r.width_mm) * kMm;
      if (soft_limits && (target < static_cast<double>(soft_limits->minus_mm) * kMm ||
                          target > static_cast<double>(soft_limits->plus_mm) * kMm)) {
        send(peer, kId, StatusCode::kRangeError);
        return;
      }
      grasp_state = GraspingState::kPositioning;
      start_motion(peer, kId,
                   MotionGoal{MotionKind::kPosition, target, clamp_speed(r.speed_mm_s), 0, 0});
    } else if constexpr (std::is_same_v<T, req::Stop>) {
      abort_motion();
      send(peer, kId, StatusCode::kSuccess);
    } else if constexpr (std::is_same_v<T, req::FastStop>) {
      fast_stop = true;
      abort_motion();
      send(peer, kId, StatusCode::kSuccess);
    } else if constexpr (std::is_same_v<T, req::AckFastStop>) {
      fast_stop = false;
      send(peer, kId, StatusCode::kSuccess);
    } else if constexpr (std::is_same_v<T, req::Grasp>) {
      if (!fast_stop && referenced && !motion) {
        grasp_state = GraspingState::kGrasping;
      }
      start_motion(peer, kId,
                   MotionGoal{MotionKind::kGrasp, static_cast<double>(r.width_mm) * kMm,
                              clamp_speed(r.speed_mm_s), 0, 0});
    } else if constexpr (std::is_same_v<T, req::Release>) {
      if (!fast_stop && referenced && !motion) {
        grasp_state = GraspingState::kReleasing;
      }
      start_motion(peer, kId,
                   MotionGoal{MotionKind::kRelease, static_cast<double>(r.width_mm) * kMm,
                              clamp_speed(r.speed_mm_s), 0, 0});
    } else if constexpr (std::is_same_v<T, req::SetAcceleration>) {
      acceleration = std::clamp(static_cast<double>(r.acceleration_mm_s2),
                                static_cast<double>(config.limits.min_acceleration_mm_s2),
                                static_cast<double>(config.limits.max_acceleration_mm_s2)) *
                     kMm;
      send(peer, kId, StatusCode::kSuccess);
    } else if constexpr (std::is_same_v<T, req::GetAcceleration>) {
      send(peer, kId, StatusCode::kSuccess, static_cast<float>(acceleration / kMm));
    } else if constexpr (std::is_same_v<T, req::SetForceLimit>) {
      // What a real gripper answers to a force outside its range is open (protocols.md §1.7): the
      // emulator clamps to its system limits, and the host's read-back (0x33) then shows it.
      force_limit =
          std::clamp(static_cast<double>(r.force), static_cast<double>(config.limits.min_force),
                     static_cast<double>(overdrive ? config.limits.overdrive_force
                                                   : config.limits.nominal_force));
      send(peer, kId, StatusCode::kSuccess);
    } else if constexpr (std::is_same_v<T, req::GetForceLimit>) {
      send(peer, kId, StatusCode::kSuccess, static_cast<float>(force_limit));
    } else if constexpr (std::is_same_v<T, req::SetSoftLimits>) {
      if (!(r.minus_mm < r.plus_mm)) {
        send(peer, kId, StatusCode::kInvalidParameter);
        return;
      }
      soft_limits = SoftLimits{r.minus_mm, r.plus_mm};
      send(peer, kId, StatusCode::kSuccess);
    } else if constexpr (std::is_same_v<T, req::GetSoftLimits>) {
      if (!soft_limits) {
        send(peer, kId, StatusCode::kNotAvailable);
        return;
      }
      send(peer, kId, StatusCode::kSuccess, *soft_limits);
    } else if constexpr (std::is_same_v<T, req::ClearSoftLimits>) {
      soft_limits.reset();
      send(peer, kId, StatusCode::kSuccess);
    } else if constexpr (std::is_same_v<T, req::OverdriveMode>) {
      overdrive = r.enable;
      send(peer, kId, StatusCode::kSuccess);
    } else if constexpr (std::is_same_v<T, req::Tare>) {
      send(peer, kId,
           grasp_state == GraspingState::kHolding ? StatusCode::kAccessDenied
                                                  : StatusCode::kSuccess);
    } else if constexpr (std::is_same_v<T, req::GetSystemState> ||
                         std::is_same_v<T, req::GetGraspingState> ||
                         std::is_same_v<T, req::GetOpeningWidth> ||
                         std::is_same_v<T, req::GetSpeed> || std::is_same_v<T, req::GetForce>) {
      poll(peer, kId, r.update);
    } else if constexpr (std::is_same_v<T, req::GetGraspingStatistics>) {
      send(peer, kId, StatusCode::kSuccess, stats);
      if (r.reset) {
        stats = {};
      }
    } else if constexpr (std::is_same_v<T, req::GetTemperature>) {
      send(peer, kId, StatusCode::kSuccess, Temperature{312});
    } else if constexpr (std::is_same_v<T, req::GetSystemInfo>) {
      send(peer, kId, StatusCode::kSuccess, config.info);
    } else if constexpr (std::is_same_v<T, req::SetDeviceTag>) {
      tag = r.tag;
      send(peer, kId, StatusCode::kSuccess);
    } else if constexpr (std::is_same_v<T, req::GetDeviceTag>) {
      send(peer, kId, StatusCode::kSuccess, DeviceTag{tag});
    } else if constexpr (std::is_same_v<T, req::GetSystemLimits>) {
      send(peer, kId, StatusCode::kSuccess, config.limits);
    } else if constexpr (std::is_same_v<T, req::FingerPowerControl> ||
                         std::is_same_v<T, req::Finger2PowerControl>) {
      send(peer, kId, StatusCode::kSuccess);
    } else if constexpr (std::is_same_v<T, req::ScriptRead> ||
                         std::is_same_v<T, req::ScriptPosition> ||
                         std::is_same_v<T, req::ScriptVelocity>) {
      script(peer, kId, r);
    } else {
      // Finger info/flags/data: this gripper has no FMF fingers whose data it could report.
      send(peer, kId, StatusCode::kNotAvailable);
    }
  }

  template <class T>
  void script(Peer& peer, CommandId id, const T& r) {
    if (config.script == ScriptLayout::kNone) {
      send(peer, id, StatusCode::kCmdUnknown);  // §1.8: no script registered the id
      return;
    }
    if (fast_stop && id != CommandId::kScriptRead) {
      send(peer, id, StatusCode::kAccessDenied);
      return;
    }
    if (id == CommandId::kScriptPosition) {
      start_motion(peer, id,
                   MotionGoal{MotionKind::kPosition, static_cast<double>(r.width_mm) * kMm,
                              clamp_speed(r.speed_mm_s), 0, 0},
                   false);
    } else if (id == CommandId::kScriptVelocity) {
      if (r.speed_mm_s == 0.0F) {
        if (motion) {
          advance();
          model->halt();
          motion.reset();
          motion_timer->cancel();
        }
      } else {
        const double v =
            std::copysign(clamp_speed(r.speed_mm_s), static_cast<double>(r.speed_mm_s));
        start_motion(peer, id, MotionGoal{MotionKind::kVelocity, 0, v, 0, 0}, false);
      }
    }
    if (fast_stop && id != CommandId::kScriptRead) {
      return;
    }
    ++script_request_count;
    if (config.script_period <= 0.0) {
      answer_script(peer, id);
      return;
    }
    // The script takes one request after another (cmd.read(), the finger's 'a' and 50 bytes,
    // cmd.send(): §1.8), each script_period long.
    const double at = std::max(clock->now(), script_free_at) + config.script_period;
    script_free_at = at;
    script_queue.push_back(ScriptAnswer{peer.weak_from_this(), id, at});
    if (script_queue.size() == 1) {
      arm_script_answer();
    }
  }

  void arm_script_answer() {
    script_timer->start(script_queue.front().at, [self = shared_from_this()] {
      if (self->script_queue.empty()) {
        return;
      }
      const ScriptAnswer a = self->script_queue.front();
      self->script_queue.pop_front();
      if (auto p = a.peer.lock()) {
        self->answer_script(*p, a.id);
      }
      if (!self->script_queue.empty()) {
        self->arm_script_answer();
      }
    });
  }

  // The script's answer with what the gripper and its fingertips read now.
  void answer_script(Peer& peer, CommandId id) {
    advance();
    const FingerReading reading = model->reading();
    if (config.script == ScriptLayout::kMeasure) {
      const float nan = std::numeric_limits<float>::quiet_NaN();
      ScriptMeasurement m;
      m.state_low = static_cast<std::uint8_t>(state_flags().bits & 0xFFU);
      m.position_mm = static_cast<float>(reading.width / kMm);
      m.speed_mm_s = static_cast<float>(reading.speed / kMm);
      m.motor_force = static_cast<float>(reading.force);
      m.finger_force = {nan, nan};
      send(peer, id, StatusCode::kSuccess, m);
      return;
    }
    ScriptTactile t;
    if (config.tactile) {
      t.tactile = config.tactile();
    }
    if (config.script == ScriptLayout::kTactilePorts) {
      t.tactile_port1.emplace();
      if (config.tactile_port1) {
        *t.tactile_port1 = config.tactile_port1();
      }
    }
    send(peer, id, StatusCode::kSuccess, t);
  }

  // --- connections ----------------------------------------------------------------------------
  void on_peer_closed(const std::shared_ptr<Peer>& peer) {
    if (config.defer_input) {  // after the frames that came before the end, as a real one would
      config.defer_input([self = shared_from_this(), peer] { self->serve_peer_closed(peer); });
      return;
    }
    serve_peer_closed(peer);
  }

  void serve_peer_closed(const std::shared_ptr<Peer>& peer) {
    peer->cancel_subscriptions();
    peers.erase(peer);
    if (stopped) {
      return;
    }
    if (peer->is_tcp() && !peer->announced_disconnect && config.fast_stop_on_drop) {
      fast_stop = true;  // §1.11: a TCP drop without 0x07 puts the gripper into FAST STOP
      abort_motion();
    }
  }

  void accept();
  void udp_receive();
  Status open_pty();

  struct ScriptAnswer {
    std::weak_ptr<Peer> peer;
    CommandId id{};
    double at = 0.0;  // the gripper's time of the answer
  };

  asio::io_context& io;
  Wsg50EmulatorConfig config;
  std::unique_ptr<FingerModel> model;
  std::shared_ptr<SimClock> clock;
  ip::tcp::acceptor acceptor;
  ip::udp::socket udp_socket;
  std::shared_ptr<Peer> udp_peer;
  std::vector<std::uint8_t> udp_buffer = std::vector<std::uint8_t>(65536);
  ip::udp::endpoint udp_sender;
  std::unique_ptr<SimTimer> motion_timer;
  std::unique_ptr<SimTimer> script_timer;
  std::deque<ScriptAnswer> script_queue;
  double script_free_at = 0.0;  // when the script has answered every request it has
  std::uint64_t script_request_count = 0;
  int pty_slave = -1;  // held open, so the master never reads a hang-up between two clients
  std::string pty_slave_name;
  std::set<std::shared_ptr<Peer>> peers;
  transport::Tap tap;
  bool stopped = false;

  double last_time = 0;
  std::optional<Motion> motion;
  bool referenced;
  bool fast_stop = false;
  bool blocked = false;
  bool axis_stopped = false;
  bool target_reached = false;
  bool command_failed = false;
  bool overdrive = false;
  double force_limit;   // N
  double acceleration;  // m/s²
  std::optional<SoftLimits> soft_limits;
  GraspingState grasp_state = GraspingState::kIdle;
  GraspingStatistics stats;
  std::string tag = "palpa-sim";
  std::uint64_t checksum_errors = 0;
};

namespace {

// A TCP connection, or the pty's master (the serial line).
template <class Stream>
struct StreamPeer final : Peer {
  StreamPeer(Stream s, std::size_t max_payload) : Peer(max_payload), socket(std::move(s)) {}

  // A frame goes out at once when the socket takes it (one on loopback always does), so frames
  // leave in the order and the turn they are made: several auto-updates due at one moment all
  // before what this thread sends next (in lockstep, the tick's monitoring message: docs/sim.md
  // "--lockstep"). Only what the socket does not take waits for an asynchronous write.
  void send(std::vector<std::uint8_t> frame) override {
    if (!socket.is_open()) {
      return;
    }
    if (queue.empty()) {
      error_code ec;
      const std::size_t n = socket.write_some(asio::buffer(frame), ec);  // non-blocking: accept()
      if (!ec && n == frame.size()) {
        return;
      }
      if (ec && ec != asio::error::would_block) {
        return;  // the connection is going: the read side sees it and closes the peer
      }
      frame.erase(frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(n));
    }
    queue.push_back(std::move(frame));
    if (queue.size() == 1) {
      write_front();
    }
  }
  void write_front() {
    auto self = std::static_pointer_cast<StreamPeer>(shared_from_this());
    asio::async_write(socket, asio::buffer(queue.front()), [self](error_code ec, std::size_t) {
      if (ec) {
        self->queue.clear();
        return;
      }
      self->queue.pop_front();
      if (!self->queue.empty()) {
        self->write_front();
      }
    });
  }
  void close() override {
    error_code ignored;
    if constexpr (std::is_same_v<Stream, ip::tcp::socket>) {
      socket.shutdown(ip::tcp::socket::shutdown_both, ignored);
    }
    socket.close(ignored);
  }
  bool is_tcp() const override { return std::is_same_v<Stream, ip::tcp::socket>; }

  void read(const std::shared_ptr<Wsg50Emulator::Impl>& owner) {
    auto self = std::static_pointer_cast<StreamPeer>(shared_from_this());
    socket.async_read_some(asio::buffer(buffer), [self, owner](error_code ec, std::size_t n) {
      if (ec) {
        self->close();
        owner->on_peer_closed(self);
        return;
      }
      owner->on_bytes(*self, std::span(self->buffer).first(n));
      self->read(owner);
    });
  }

  Stream socket;
  std::array<std::uint8_t, 4096> buffer{};
  std::deque<std::vector<std::uint8_t>> queue;
};

using TcpPeer = StreamPeer<ip::tcp::socket>;
using PtyPeer = StreamPeer<asio::posix::stream_descriptor>;

struct UdpPeer final : Peer {
  UdpPeer(ip::udp::socket& s, std::size_t max_payload) : Peer(max_payload), socket(s) {}
  void send(std::vector<std::uint8_t> frame) override {
    if (!socket.is_open() || endpoint.port() == 0) {
      return;
    }
    auto data = std::make_shared<std::vector<std::uint8_t>>(std::move(frame));
    socket.async_send_to(asio::buffer(*data), endpoint, [data](error_code, std::size_t) {});
  }
  void close() override {}
  bool is_tcp() const override { return false; }

  ip::udp::socket& socket;
  ip::udp::endpoint endpoint;
};

}  // namespace

void Wsg50Emulator::Impl::accept() {
  acceptor.async_accept([self = shared_from_this()](error_code ec, ip::tcp::socket socket) {
    if (ec) {
      return;  // closed by stop()
    }
    error_code ignored;
    socket.set_option(ip::tcp::no_delay(true), ignored);
    // The gripper's frames leave at once, not on a pacing timer (tcp_congestion.hpp); without it
    // the link still works, only its order with the FRI datagrams is looser.
    (void)transport::use_device_congestion_control(socket.native_handle());
    // TcpPeer::send writes at once and must never block this thread; the reads are asynchronous.
    socket.non_blocking(true, ignored);
    auto peer = std::make_shared<TcpPeer>(std::move(socket), self->config.max_payload);
    self->peers.insert(peer);
    peer->read(self);
    self->accept();
  });
}

void Wsg50Emulator::Impl::udp_receive() {
  udp_socket.async_receive_from(asio::buffer(udp_buffer), udp_sender,
                                [self = shared_from_this()](error_code ec, std::size_t n) {
                                  if (ec) {
                                    return;
                                  }
                                  auto& peer = static_cast<UdpPeer&>(*self->udp_peer);
                                  peer.endpoint = self->udp_sender;
                                  self->on_bytes(peer, std::span(self->udp_buffer).first(n));
                                  self->udp_receive();
                                });
}

Status Wsg50Emulator::Impl::open_pty() {
  // Raw from the start (8 bits, no echo): the frames are binary. The line's 8N2 (§1.1) is the
  // host's to set on its side; a pty carries the bytes whatever the termios says.
  termios raw{};
  ::cfmakeraw(&raw);
  raw.c_cflag |= CLOCAL | CREAD | CSTOPB;
  raw.c_cc[VMIN] = 1;
  raw.c_cc[VTIME] = 0;
  int master = -1;
  if (::openpty(&master, &pty_slave, nullptr, &raw, nullptr) != 0) {
    return fail("wsg50 emulator: openpty: " + palpa::errno_text(errno));
  }
  ::fcntl(master, F_SETFD, FD_CLOEXEC);
  ::fcntl(pty_slave, F_SETFD, FD_CLOEXEC);
  std::array<char, 256> name{};
  pty_slave_name = ::ttyname_r(pty_slave, name.data(), name.size()) == 0 ? name.data() : "";
  if (!config.pty_link.empty()) {
    ::unlink(config.pty_link.c_str());
    if (::symlink(pty_slave_name.c_str(), config.pty_link.c_str()) != 0) {
      const int e = errno;
      ::close(master);
      return fail("wsg50 emulator: symlink " + config.pty_link + ": " + palpa::errno_text(e));
    }
  }
  asio::posix::stream_descriptor stream(io);
  error_code ec;
  stream.assign(master, ec);
  if (!ec) {
    stream.non_blocking(true, ec);  // StreamPeer::send writes at once (see accept())
  }
  if (ec) {
    ::close(master);
    return fail("wsg50 emulator: pty: " + ec.message());
  }
  auto peer = std::make_shared<PtyPeer>(std::move(stream), config.max_payload);
  peers.insert(peer);
  peer->read(shared_from_this());
  return {};
}

Wsg50Emulator::Wsg50Emulator(asio::io_context& io, Wsg50EmulatorConfig config,
                             std::unique_ptr<FingerModel> model, std::shared_ptr<SimClock> clock)
    : impl_(std::make_shared<Impl>(io, std::move(config), std::move(model), std::move(clock))) {}

// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
Wsg50Emulator::~Wsg50Emulator() {
  stop();
}

Status Wsg50Emulator::start() {
  auto& im = *impl_;
  error_code ec;
  const auto address = ip::make_address(im.config.address, ec);
  if (ec) {
    return fail("wsg50 emulator: address " + im.config.address + ": " + ec.message());
  }
  const ip::tcp::endpoint ep(address, im.config.tcp_port);
  im.acceptor.open(ep.protocol(), ec);
  if (!ec) {
    im.acceptor.set_option(ip::tcp::acceptor::reuse_address(true), ec);
  }
  if (!ec) {
    im.acceptor.bind(ep, ec);
  }
  if (!ec) {
    im.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  }
  if (ec) {
    return fail("wsg50 emulator: tcp " + im.config.address + ":" +
                std::to_string(im.config.tcp_port) + ": " + ec.message());
  }
  if (im.config.udp) {
    const ip::udp::endpoint uep(address, im.config.udp_port);
    im.udp_socket.open(uep.protocol(), ec);
    if (!ec) {
      im.udp_socket.bind(uep, ec);
    }
    if (ec) {
      return fail("wsg50 emulator: udp " + im.config.address + ":" +
                  std::to_string(im.config.udp_port) + ": " + ec.message());
    }
    im.udp_peer = std::make_shared<UdpPeer>(im.udp_socket, im.config.max_payload);
    im.udp_receive();
  }
  if (im.config.pty) {
    if (Status opened = im.open_pty(); !opened) {
      return opened;
    }
  }
  im.stopped = false;
  im.accept();
  return {};
}

void Wsg50Emulator::stop() {
  auto& im = *impl_;
  im.stopped = true;
  error_code ignored;
  im.acceptor.close(ignored);
  im.udp_socket.close(ignored);
  im.motion_timer->cancel();
  im.motion.reset();
  im.script_timer->cancel();
  im.script_queue.clear();
  for (const auto& p : std::vector<std::shared_ptr<Peer>>(im.peers.begin(), im.peers.end())) {
    p->cancel_subscriptions();
    p->close();
  }
  im.peers.clear();
  if (im.udp_peer) {
    im.udp_peer->cancel_subscriptions();
  }
  if (im.pty_slave >= 0) {
    ::close(im.pty_slave);
    im.pty_slave = -1;
  }
  if (!im.config.pty_link.empty() && !im.pty_slave_name.empty()) {
    ::unlink(im.config.pty_link.c_str());
  }
}

std::uint16_t Wsg50Emulator::tcp_port() const {
  error_code ec;
  const auto ep = impl_->acceptor.local_endpoint(ec);
  return ec ? 0 : ep.port();
}

std::uint16_t Wsg50Emulator::udp_port() const {
  error_code ec;
  const auto ep = impl_->udp_socket.local_endpoint(ec);
  return ec ? 0 : ep.port();
}

const std::string& Wsg50Emulator::pty_path() const {
  return impl_->config.pty_link.empty() ? impl_->pty_slave_name : impl_->config.pty_link;
}
const std::string& Wsg50Emulator::pty_device() const {
  return impl_->pty_slave_name;
}
std::uint64_t Wsg50Emulator::script_requests() const {
  return impl_->script_request_count;
}

std::size_t Wsg50Emulator::connection_count() const {
  return impl_->peers.size();
}
FingerModel& Wsg50Emulator::model() {
  return *impl_->model;
}
wsg50::SystemState Wsg50Emulator::system_state() const {
  return impl_->state_flags();
}
bool Wsg50Emulator::fast_stop() const {
  return impl_->fast_stop;
}
double Wsg50Emulator::force_limit() const {
  return impl_->force_limit;
}

std::optional<wsg50::SoftLimits> Wsg50Emulator::soft_limits() const {
  return impl_->soft_limits;
}
void Wsg50Emulator::set_tap(transport::Tap tap) {
  impl_->tap = std::move(tap);
}
std::uint64_t Wsg50Emulator::checksum_errors() const {
  return impl_->checksum_errors;
}

}  // namespace palpa::sim
