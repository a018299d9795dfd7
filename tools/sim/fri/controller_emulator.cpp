#include "tools/sim/fri/controller_emulator.hpp"

#include <sys/socket.h>
#include <sys/types.h>

#include <cstring>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "drivers/fri/codec.hpp"
#include "tools/sim/fri/kernel_timestamp.hpp"

namespace palpa::sim::fri {

using pf::Quality;
using pf::SessionState;

EmulatorClock::EmulatorClock(double time_scale) : scale_(time_scale), start_(Real::now()) {
  if (!std::isfinite(time_scale) || time_scale <= 0.0) {
    throw std::invalid_argument("fri emulator: time_scale must be positive");
  }
}

void EmulatorClock::restart() noexcept {
  start_ = Real::now();
}

double EmulatorClock::now() const noexcept {
  return emulated(Real::now() - start_);
}

double EmulatorClock::emulated(Real::duration real_span) const noexcept {
  return std::chrono::duration<double>(real_span).count() * scale_;
}

EmulatorClock::Real::duration EmulatorClock::real(double emulated_seconds) const noexcept {
  return std::chrono::duration_cast<Real::duration>(
      std::chrono::duration<double>(emulated_seconds / scale_));
}

pf::JointArray EmulatorConfig::iiwa7_max_speed() noexcept {
  constexpr double kDeg = std::numbers::pi / 180.0;
  return {98 * kDeg, 98 * kDeg, 100 * kDeg, 130 * kDeg, 140 * kDeg, 180 * kDeg, 180 * kDeg};
}

ControllerEmulator::ControllerEmulator(asio::io_context& io, const EmulatorConfig& config)
    : config_(config),
      clock_(config.time_scale),
      socket_(io),
      io_(io),
      timer_(io),
      rating_(config.quality) {
  if (config.send_period_ms < 1 || config.send_period_ms > 10) {
    throw std::invalid_argument("fri emulator: send_period_ms must be 1 … 10");
  }
  if (config.receive_multiplier < 1) {
    throw std::invalid_argument("fri emulator: receive_multiplier must be >= 1");
  }
  for (double v : config.max_joint_speed) {
    if (!std::isfinite(v) || v <= 0.0) {
      throw std::invalid_argument("fri emulator: max_joint_speed must be positive");
    }
  }
  if (!std::isfinite(config.lockstep_max_speed) || config.lockstep_max_speed < 0.0) {
    throw std::invalid_argument("fri emulator: lockstep_max_speed must be 0 or positive");
  }
  actual_ = config.initial_joint_position;
  setpoint_ = actual_;
  real_period_ = clock_.real(1e-3 * config.send_period_ms);
}

void ControllerEmulator::start() {
  if (config_.socket_fd >= 0) {
    const int fd = config_.socket_fd;
    config_.socket_fd = -1;  // owned by socket_ now, even if assign throws (asio closes it then)
    socket_.assign(config_.bind.protocol(), fd);
  } else {
    socket_.open(config_.bind.protocol());
  }
  socket_.bind(config_.bind);
  // The kernel's arrival time of each answer: the rating must judge the client, not how late this
  // process (sharing the CPU with palpad and the rest of the world) got round to reading it.
  const int on = 1;
  ::setsockopt(socket_.native_handle(), SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  socket_.non_blocking(true);
  running_ = true;
  clock_.restart();
  wall_start_ = std::chrono::system_clock::now();
  open_session();
  arm_receive();
  if (config_.start_held) {
    held_ = true;
    return;
  }
  next_tick_ = clock_.real_now();
  tick_scheduled_ = next_tick_;
  last_tick_end_ = next_tick_;
  tick();
}

// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
void ControllerEmulator::release() noexcept {
  if (!held_ || !running_) {
    return;
  }
  held_ = false;
  clock_.restart();
  wall_start_ = std::chrono::system_clock::now();
  next_tick_ = clock_.real_now();
  tick_scheduled_ = next_tick_;
  last_tick_end_ = next_tick_;
  tick();
}

// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
void ControllerEmulator::stop() noexcept {
  running_ = false;
  error_code ignored;
  timer_.cancel();
  socket_.close(ignored);
}

asio::ip::udp::endpoint ControllerEmulator::local_endpoint() const {
  return socket_.local_endpoint();
}

void ControllerEmulator::open_session() noexcept {
  if (state_ != SessionState::kIdle) {
    return;
  }
  session_open_ = true;
  rating_.reset();
  ticks_since_answer_ = 0;
  missed_through_ = sequence_ == 0 ? std::nullopt : std::optional<std::uint32_t>(sequence_ - 1);
}

// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
void ControllerEmulator::schedule() noexcept {
  if (config_.lockstep) {
    schedule_lockstep();
    return;
  }
  next_tick_ += real_period_;
  const auto now = clock_.real_now();
  if (now > next_tick_ + real_period_) {
    // This thread was held up: resume the grid one period after the message just sent. Ticking at
    // once would leave the client microseconds to answer it and count the emulator's lateness as
    // the client's miss.
    ++stats_.overruns;
    next_tick_ = now + real_period_;
  }
  tick_scheduled_ = next_tick_;
  timer_.expires_at(next_tick_);
  timer_.async_wait([this](const error_code& ec) {
    if (!ec && running_) {
      tick();
    }
  });
}

// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
void ControllerEmulator::schedule_lockstep() noexcept {
  const std::uint64_t generation = ++lockstep_generation_;
  // No answer due for this message (receiveMultiplier > 1, §3.7): the next one goes out at once.
  if (state_ != SessionState::kIdle && ticks_since_answer_ < config_.receive_multiplier) {
    lockstep_waiting_ = false;
    next_lockstep_tick(generation);
    return;
  }
  lockstep_waiting_ = true;
  timer_.expires_after(config_.lockstep_timeout);
  timer_.async_wait([this, generation](const error_code& ec) {
    if (!ec && running_ && generation == lockstep_generation_) {
      lockstep_waiting_ = false;
      tick();  // no answer: tick() counts it missed
    }
  });
}

// The answer to the message last sent: the next tick is posted rather than run here, so that what
// else arrived with the answer (a fingertip request, a gripper command) is handled before the world
// moves on.
// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
void ControllerEmulator::lockstep_answered(std::uint32_t reflected) noexcept {
  if (!lockstep_waiting_ || reflected + 1 != sequence_) {
    return;
  }
  lockstep_waiting_ = false;
  const std::uint64_t generation = ++lockstep_generation_;  // the timeout's wait is stale now
  timer_.cancel();
  next_lockstep_tick(generation);
}

// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
void ControllerEmulator::next_lockstep_tick(std::uint64_t generation) noexcept {
  auto run = [this, generation] {
    if (running_ && generation == lockstep_generation_) {
      tick();
    }
  };
  if (config_.lockstep_max_speed > 0.0) {
    // tick_scheduled_ is the last tick's start in lockstep (tick()).
    const auto earliest =
        tick_scheduled_ +
        std::chrono::duration_cast<EmulatorClock::Real::duration>(std::chrono::duration<double>(
            1e-3 * config_.send_period_ms / config_.lockstep_max_speed));
    if (clock_.real_now() < earliest) {
      timer_.expires_at(earliest);
      timer_.async_wait([run](const error_code& ec) {
        if (!ec) {
          run();
        }
      });
      return;
    }
  }
  asio::post(io_, run);
}

// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
void ControllerEmulator::tick() noexcept {
  // A tick that runs over D/10 late shows this thread could not run in the meantime (its timer
  // wake-up is otherwise within tens of microseconds): on a shared machine the client (at no higher
  // priority, on the same core) could not either, so that time is not held against it. When the
  // stall began after the previous tick ended cannot be seen from here; the client is given the
  // whole gap.
  const auto started = clock_.real_now();
  if (config_.lockstep) {
    tick_scheduled_ = started;  // a lockstep tick is due when it runs: never held up
  }
  const bool held_up = started - tick_scheduled_ > real_period_ * config_.receive_multiplier / 10;
  if (held_up) {
    ++stats_.held_up_ticks;
    note_stall(std::min(last_tick_end_, tick_scheduled_), started);
  }
  // Answers that arrived before this tick count as answered, whichever handler the loop ran first.
  drain_answers();
  // An answer is due once per receiveMultiplier messages while a session is open (§3.7).
  if (state_ != SessionState::kIdle) {
    if (ticks_since_answer_ >= config_.receive_multiplier) {
      // The client is owed the whole deadline D from the moment the first unanswered message really
      // left: until then the check waits for the next tick (and an answer that comes meanwhile is
      // rated by its own latency, late if above D). So a tick of this thread that comes early after
      // a late one never turns the emulator's lateness into the client's miss.
      const std::uint32_t first = sequence_ - ticks_since_answer_;
      const Sent& slot = sent_[first % kSentRing];
      if (held_up || (slot.valid && slot.sequence == first &&
                      clock_.real_now() - slot.at < real_period_ * config_.receive_multiplier)) {
        ++stats_.deferred_checks;
      } else {
        rating_.add(Answer::kMissed);
        ++stats_.missed;
        ticks_since_answer_ = 0;
        if (sequence_ != 0) {
          missed_through_ = sequence_ - 1;
        }
      }
    }
  }
  update_state();
  step_joints(1e-3 * config_.send_period_ms);
  if (config_.on_tick) {
    config_.on_tick(*this);
  }
  send_monitoring();
  if (state_ != SessionState::kIdle) {
    ++ticks_since_answer_;
  }
  schedule();
  // Held up after the send (the client, below this thread on the same core, waited too).
  last_tick_end_ = clock_.real_now();
  if (!config_.lockstep &&
      last_tick_end_ - last_sent_ > real_period_ * config_.receive_multiplier / 10) {
    ++stats_.held_up_ticks;
    note_stall(last_sent_, last_tick_end_);
  }
}

void ControllerEmulator::note_stall(EmulatorClock::Real::time_point from,
                                    EmulatorClock::Real::time_point to) noexcept {
  stalls_[next_stall_] = Stall{from, to};
  next_stall_ = (next_stall_ + 1) % stalls_.size();
}

EmulatorClock::Real::duration ControllerEmulator::stalled_within(
    EmulatorClock::Real::time_point from, EmulatorClock::Real::time_point to) const noexcept {
  EmulatorClock::Real::duration total{};
  for (const Stall& s : stalls_) {
    const auto overlap = std::min(s.to, to) - std::max(s.from, from);
    if (overlap > EmulatorClock::Real::duration::zero()) {
      total += overlap;
    }
  }
  return total;
}

void ControllerEmulator::update_state() noexcept {
  const Quality q = rating_.quality();
  switch (state_) {
    case SessionState::kIdle:
      if (session_open_) {
        state_ = SessionState::kMonitoringWait;
      }
      break;
    case SessionState::kMonitoringWait:
      if (q >= Quality::kGood) {
        state_ = SessionState::kMonitoringReady;
      }
      break;
    case SessionState::kMonitoringReady:
      if (q < Quality::kGood) {
        state_ = SessionState::kMonitoringWait;
      } else if (motion_requested_) {
        state_ = SessionState::kCommandingWait;
        wait_cycles_ = 0;
      }
      break;
    case SessionState::kCommandingWait:
      if (q == Quality::kPoor) {
        abort_session();
      } else if (!motion_requested_) {
        state_ = SessionState::kMonitoringReady;
      } else if (++wait_cycles_ >= config_.commanding_wait_cycles && q >= Quality::kGood) {
        setpoint_ = actual_;
        state_ = SessionState::kCommandingActive;
      }
      break;
    case SessionState::kCommandingActive:
      if (q == Quality::kPoor) {
        abort_session();
      } else if (!motion_requested_) {
        state_ = SessionState::kMonitoringReady;
      }
      break;
  }
  if (state_ != SessionState::kCommandingActive) {
    setpoint_ = actual_;
  }
}

// Quality POOR while commanding: the controller disposes the FRI session and stops the overlay
// motion (§3.7 field reports); the client sees IDLE until the application opens a new session.
void ControllerEmulator::abort_session() noexcept {
  ++stats_.sessions_aborted;
  motion_requested_ = false;
  session_open_ = false;
  state_ = SessionState::kIdle;
}

void ControllerEmulator::step_joints(double dt) noexcept {
  for (std::size_t i = 0; i < pf::kJointCount; ++i) {
    const double max_step = config_.max_joint_speed[i] * dt;
    const double step = std::clamp(setpoint_[i] - actual_[i], -max_step, max_step);
    actual_[i] += step;
    stats_.max_joint_speed_seen = std::max(stats_.max_joint_speed_seen, std::fabs(step) / dt);
  }
}

void ControllerEmulator::send_monitoring() noexcept {
  pf::MonitoringMessage m;
  m.header = {pf::kMonitoringMessageId, sequence_, last_client_sequence_.value_or(0)};
  pf::RobotInfo robot;
  robot.joint_count = static_cast<std::int32_t>(pf::kJointCount);
  robot.safety_state = pf::SafetyState::kNormal;
  robot.drive_state = std::array<pf::DriveState, pf::kJointCount>{};
  robot.drive_state->fill(pf::DriveState::kActive);
  robot.operation_mode = pf::OperationMode::kAutomatic;
  robot.control_mode = pf::ControlMode::kPosition;
  m.robot_info = robot;
  const pf::JointArray zeros{};
  m.measured_joint_position = actual_;
  m.measured_torque = zeros;
  if (!pf::uses_schema_2(config_.version)) {
    m.commanded_joint_position = setpoint_;
  }
  m.commanded_torque = zeros;
  m.external_torque = zeros;
  if (config_.version == pf::Version::k2_7) {
    m.external_force = pf::CartesianArray{};
  }
  std::int64_t ns = 0;
  if (config_.timestamp_clock) {
    ns = static_cast<std::int64_t>(std::llround(std::max(0.0, config_.timestamp_clock()) * 1e9));
  } else {
    const auto wall = wall_start_ + std::chrono::duration_cast<std::chrono::system_clock::duration>(
                                        std::chrono::duration<double>(clock_.now()));
    ns = std::chrono::duration_cast<std::chrono::nanoseconds>(wall.time_since_epoch()).count();
  }
  m.timestamp = pf::TimeStamp{static_cast<std::uint32_t>(ns / 1'000'000'000),
                              static_cast<std::uint32_t>(ns % 1'000'000'000)};
  m.connection_info = pf::ConnectionInfo{state_, rating_.quality(), config_.send_period_ms,
                                         config_.receive_multiplier};
  const bool overlay =
      state_ == SessionState::kCommandingWait || state_ == SessionState::kCommandingActive;
  if (overlay) {
    m.ipo_joint_position = actual_;  // present only while a joint overlay runs (§3.6.2)
  }
  m.client_command_mode =
      overlay ? pf::ClientCommandMode::kPosition : pf::ClientCommandMode::kNoCommand;
  m.overlay_type = overlay ? pf::OverlayType::kJoint : pf::OverlayType::kNone;
  m.tracking_performance = state_ == SessionState::kCommandingActive ? 1.0 : 0.0;

  if (config_.before_send) {
    config_.before_send(m);
  }
  const auto encoded = pf::encode_monitoring(m, config_.version, config_.joint_encoding, tx_);
  if (!encoded) {
    ++stats_.send_errors;
    return;
  }
  Sent& slot = sent_[sequence_ % kSentRing];
  const auto before = clock_.real_now();
  error_code ec;
  socket_.send_to(asio::buffer(tx_.data(), *encoded), config_.client, 0, ec);
  const auto after = clock_.real_now();
  last_sent_ = after;
  const auto half_deadline = real_period_ * config_.receive_multiplier / 2;
  slot = Sent{sequence_, before, true, after - before > half_deadline};
  if (before - tick_scheduled_ > half_deadline) {
    ++stats_.late_sends;
  }
  if (ec) {
    ++stats_.send_errors;
  } else {
    ++stats_.sent;
  }
  ++sequence_;
}

void ControllerEmulator::arm_receive() noexcept {
  socket_.async_wait(asio::ip::udp::socket::wait_read, [this](const error_code& ec) {
    if (!running_ || ec == asio::error::operation_aborted) {
      return;
    }
    drain_answers();
    arm_receive();
  });
}

// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
void ControllerEmulator::drain_answers() noexcept {
  if (!running_) {
    return;
  }
  for (;;) {
    sockaddr_storage from{};
    const auto d = receive_stamped(socket_.native_handle(), rx_, MSG_DONTWAIT, &from);
    if (!d) {
      return;  // EAGAIN: nothing more waiting
    }
    std::memcpy(sender_.data(), &from, std::min<std::size_t>(d->sender_size, sizeof from));
    sender_.resize(d->sender_size);
    on_answer(d->size, d->arrival);
  }
}

// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
void ControllerEmulator::on_answer(std::size_t bytes,
                                   std::chrono::steady_clock::time_point now) noexcept {
  if (sender_ != config_.client) {
    ++stats_.foreign;
    return;
  }
  pf::CommandMessage command;
  if (!pf::decode_command({rx_.data(), bytes}, config_.version, command)) {
    ++stats_.undecodable;
    return;
  }
  ++stats_.answers;
  if (last_client_sequence_ && command.header.sequence != *last_client_sequence_ + 1) {
    ++stats_.client_sequence_gaps;
  }
  last_client_sequence_ = command.header.sequence;

  const std::uint32_t reflected = command.header.reflected_sequence;
  const Sent& slot = sent_[reflected % kSentRing];
  const bool known = slot.valid && slot.sequence == reflected && reflected < sequence_;
  const bool newer = !last_reflected_ || reflected > *last_reflected_;
  if (!known || !newer) {
    ++stats_.reflected_errors;
  } else {
    last_reflected_ = reflected;
    const auto latency = now - slot.at;
    stats_.round_trip.add(std::chrono::duration_cast<std::chrono::nanoseconds>(latency).count());
    if (missed_through_ && reflected <= *missed_through_) {
      ++stats_.answered_after_missed;  // already counted as missed
    } else if (slot.held_up) {
      ++stats_
            .held_up_sends;  // this thread stalled inside send_to: the latency is not the client's
      ticks_since_answer_ = 0;
    } else if (state_ != SessionState::kIdle) {
      const double deadline = 1e-3 * config_.send_period_ms * config_.receive_multiplier;
      // In lockstep no emulated time passes while the client works: every answer is prompt.
      const double seconds = config_.lockstep ? 0.0 : clock_.emulated(latency);
      const Answer a = seconds <= deadline / 2 ? Answer::kPrompt
                       : seconds <= deadline   ? Answer::kSlow
                                               : Answer::kLate;
      // Late only because of a stall of this thread while the answer was on its way: without the
      // stall's overlap the answer would have been in time.
      const auto overlap =
          a == Answer::kLate ? stalled_within(slot.at, now) : EmulatorClock::Real::duration{};
      if (a == Answer::kLate && overlap > EmulatorClock::Real::duration::zero() &&
          clock_.emulated(latency - overlap) <= deadline) {
        ++stats_.stalled_answers;
      } else {
        rating_.add(a);
        ++(a == Answer::kPrompt ? stats_.prompt : a == Answer::kSlow ? stats_.slow : stats_.late);
      }
      ticks_since_answer_ = 0;
    }
  }

  if (state_ == SessionState::kCommandingActive && command.joint_position) {
    const auto& q = *command.joint_position;
    if (std::all_of(q.begin(), q.end(), [](double v) { return std::isfinite(v); })) {
      setpoint_ = q;
      ++stats_.commands_applied;
    } else {
      ++stats_.commands_rejected;
    }
  }
  if (config_.lockstep && known && newer) {
    lockstep_answered(reflected);
  }
}

}  // namespace palpa::sim::fri
