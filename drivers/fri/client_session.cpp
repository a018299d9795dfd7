#include "drivers/fri/client_session.hpp"

#include <linux/sockios.h>
#include <sys/ioctl.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "robot/kinematics.hpp"

namespace palpa::fri {

using Clock = std::chrono::steady_clock;

namespace {

// The guard as the session runs it: the step time from the configured period and multiplier, and
// monitor-only without a controller address (issue 16).
GuardConfig session_guard(const ClientConfig& config) {
  if (config.send_period_ms < 1 || config.receive_multiplier < 1) {
    throw std::invalid_argument("fri client: send_period_ms and receive_multiplier must be >= 1");
  }
  GuardConfig g = config.guard;
  g.step_time = 1e-3 * config.send_period_ms * config.receive_multiplier;
  g.monitor_only = g.monitor_only || !config.controller_address;
  return g;
}

// The send periods an interval of `ratio` periods left without a message: one definition for
// missed_cycles and missed_arrivals (intervals of ≥ 1.5 periods, rounded, docs/fri.md).
std::uint64_t periods_missed(double ratio) noexcept {
  return ratio >= 1.5 ? static_cast<std::uint64_t>(std::lround(ratio)) - 1 : 0;
}

// This thread's CPU time (CLOCK_THREAD_CPUTIME_ID: one system call, no allocation).
std::int64_t thread_cpu_ns() noexcept {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

}  // namespace

ClientSession::ClientSession(asio::io_context& io, const ClientConfig& config, ExplorerHook& hook)
    : config_(config),
      hook_(hook),
      guard_(session_guard(config)),
      socket_(io),
      local_port_(config.local.port()) {
  if (!std::isfinite(config.late_margin) || config.late_margin <= 0.0) {
    throw std::invalid_argument(
        "fri client: late_margin must be a positive fraction of the send period");
  }
  stats_.monitor_only = guard_.monitor_only();
  state_.monitor_only = guard_.monitor_only();
}

void ClientSession::clear_guard_stop() noexcept {
  guard_.clear_stop();
  retrack_ = true;
  stats_.guard_stop = GuardStop::kNone;
  stats_.guard_stop_detail = {};
}

void ClientSession::start() {
  socket_.open(config_.local.protocol());
  socket_.bind(config_.local);
  socket_.non_blocking(true);  // send_to on the cycle path must never block
  local_port_ = socket_.local_endpoint().port();
  // The first SIOCGSTAMPNS switches the kernel's receive stamps on (and fails: nothing received
  // yet), so that account_pickup() has a stamp from the first datagram on. Not SO_TIMESTAMPNS:
  // with it the stamp goes only to recvmsg's control data, which asio's receive does not read.
  timespec unused{};
  (void)::ioctl(socket_.native_handle(), SIOCGSTAMPNS, &unused);
  running_ = true;
  arm();
}

void ClientSession::stop() noexcept {
  running_ = false;
  error_code ignored;
  socket_.close(ignored);
}

asio::ip::udp::endpoint ClientSession::local_endpoint() const {
  return socket_.local_endpoint();
}

ClientSession::ResumePoint ClientSession::resume_point() const noexcept {
  return {sequence_, send_counter_, stats_.session_state, guard_.last_safe()};
}

void ClientSession::resume(const ResumePoint& point) noexcept {
  sequence_ = point.sequence;
  send_counter_ = point.send_counter;
  stats_.session_state = point.state;  // no "entering COMMANDING_ACTIVE" on the first datagram
  guard_.track(point.reference, GuardSource::kCommand);
}

// A wait for readability, then the reads, rather than an asynchronous receive: Asio tries a
// receive at once when one is started, so a datagram that came while this thread was busy would be
// handled before the device bytes that arrived ahead of it (they wait for the reactor). The wait
// goes through the reactor, which reports the sockets in the order their data came: a cycle sees
// every gripper and fingertip byte that arrived before its datagram (docs/fri.md, "Receiving").
void ClientSession::arm() noexcept {
  socket_.async_wait(asio::ip::udp::socket::wait_read, ReceiveHandler{this});
}

bool ClientSession::from_controller() const noexcept {
  if (!config_.controller_address) {
    return true;
  }
  return sender_.address() == *config_.controller_address &&
         sender_.port() == config_.controller_port.value_or(local_port_);
}

// Asio's error_code overloads throw only on allocation failure: then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
void ClientSession::on_readable(const error_code& ec) noexcept {
  if (!running_ || ec == asio::error::operation_aborted) {
    return;
  }
  if (ec) {
    ++stats_.receive_errors;
  }
  if (drain() && running_) {
    arm();
  }
}

// NOLINTNEXTLINE(bugprone-exception-escape): as on_readable
bool ClientSession::drain() noexcept {
  constexpr int kErrorsInARow = 8;
  // The datagram that woke the wait, and those queued behind it already then (a late thread): the
  // reactor is edge-triggered, so no later wake comes for them. Not one that arrives while a cycle
  // runs — the answer to this cycle's datagram may bring the next at once (a simulator in
  // lockstep), ahead of the device bytes sent before it: that one comes through the reactor too.
  int errors_in_a_row = 0;
  bool more = true;
  while (running_ && more) {
    if (read_first_ != nullptr && read_first_->waiting()) {
      if (read_first_turns_ < kReadFirstTurns) {
        // The device sessions' reads wait for the reactor: a posted handler queues behind its
        // next look, and once that has found the device readable, behind the read (and behind
        // the completions the read posts). The datagram waits in the socket meanwhile.
        ++read_first_turns_;
        ++stats_.read_first_turns;
        asio::post(socket_.get_executor(), ReceiveHandler{this});
        return false;
      }
      ++stats_.read_first_exhausted;
    }
    read_first_turns_ = 0;
    error_code receive_error;
    const std::size_t bytes = socket_.receive_from(asio::buffer(rx_), sender_, 0, receive_error);
    const Clock::time_point received = Clock::now();
    if (receive_error == asio::error::would_block || receive_error == asio::error::try_again) {
      break;
    }
    error_code available_error;
    more = socket_.available(available_error) > 0 && !available_error;
    if (receive_error) {
      // A UDP error (an ICMP report) is given once and the queue goes on behind it; one that
      // repeats is left to the next wake.
      ++stats_.receive_errors;
      if (++errors_in_a_row == kErrorsInARow) {
        break;
      }
      more = true;
      continue;
    }
    errors_in_a_row = 0;
    account_pickup();
    process(bytes, received);
    cpu_after_cycle_ns_ = thread_cpu_ns();
  }
  return true;
}

void ClientSession::inject(std::span<const std::uint8_t> datagram,
                           const asio::ip::udp::endpoint& from,
                           Clock::time_point received) noexcept {
  // Cut to the receive buffer as the socket does, so an oversized datagram is rejected the same
  // way.
  const std::size_t n = std::min(datagram.size(), rx_.size());
  if (n > 0) {
    std::memcpy(rx_.data(), datagram.data(), n);
  }
  sender_ = from;
  process(n, received);
}

void ClientSession::process(std::size_t bytes, Clock::time_point received) noexcept {
  if (tap_ != nullptr && from_controller()) {
    tap_->datagram(false, {rx_.data(), bytes}, received);
  }
  if (++stats_.datagrams; !from_controller()) {
    ++stats_.foreign_datagrams;
  } else if (auto decoded = decode_monitoring({rx_.data(), bytes}, config_.version, state_.message);
             !decoded) {
    ++stats_.decode_errors[static_cast<std::size_t>(decoded.error())];
    stats_.last_decode_error = decoded.error();
  } else {
    reply_to_ = sender_;  // answers go to the sender of the latest monitoring message (§3.1)
    cycle(received);
  }
}

void ClientSession::cycle(Clock::time_point received) noexcept {
  const MonitoringMessage& m = state_.message;
  // Absent connection info decodes as defaults (§3.3): IDLE, POOR, no period, multiplier 0.
  const ConnectionInfo connection = m.connection_info.value_or(ConnectionInfo{});
  // Timing is judged against the configured period: the datagram's own claim is not trusted.
  const std::uint32_t period_ms = config_.send_period_ms;
  ++stats_.cycles;
  account_timing(received, period_ms);
  account_state(connection);
  if (connection.session_state == SessionState::kIdle) {  // §3.7 step 5: nothing is sent
    ++stats_.idle_cycles;
    return;
  }
  check_connection(connection);
  check_positions();

  state_.session_state = connection.session_state;
  state_.quality = connection.quality;
  state_.sample_time = 1e-3 * period_ms;
  state_.received_at = received;
  state_.guard_stop = guard_.stop_reason();
  state_.guard_stop_detail = guard_.stop_detail();
  if (m.measured_joint_position &&
      std::all_of(m.measured_joint_position->begin(), m.measured_joint_position->end(),
                  [](double q) { return std::isfinite(q); })) {
    const estimation::JointVector q =
        Eigen::Map<const estimation::JointVector>(m.measured_joint_position->data());
    state_.grasp_rotation = estimation::grasp_rotation(q, config_.rotation_flange_grasp);
  } else {
    state_.grasp_rotation.reset();
  }
  const std::optional<JointArray> proposal = hook_.on_cycle(state_);

  // Commands are applied once per configured receiveMultiplier messages; the guard's step is the
  // configured period × multiplier (command_guard.hpp).
  build_command(connection.session_state, proposal);

  // §3.7 step 7: answer every receiveMultiplier-th message — the configured one: a datagram that
  // says otherwise has stopped the guard above, and the answers keep their configured rhythm.
  if (++send_counter_ >= config_.receive_multiplier) {
    send_counter_ = 0;
    send(received, period_ms);
  }
  stats_.guard_stop = guard_.stop_reason();
  stats_.guard_stop_joint = guard_.stop_joint();
  stats_.guard_stop_detail = guard_.stop_detail();
  stats_.guard_holds = guard_.held_cycles();
}

void ClientSession::check_connection(const ConnectionInfo& connection) noexcept {
  // A period or multiplier other than the configured one means the robot application changed
  // under palpa (or the sender is not the controller): one such message stops the guard, which an
  // operator acknowledges (docs/protocols.md, "What palpa checks"). 0 and 1 both mean "every
  // message" (§3.7).
  const std::uint32_t multiplier =
      std::max<std::uint32_t>(connection.receive_multiplier.value_or(0), 1);
  if (connection.send_period_ms != config_.send_period_ms) {
    ++stats_.protocol_faults;
    guard_.protocol_fault(GuardSource::kSendPeriod, connection.send_period_ms.value_or(0),
                          config_.send_period_ms);
  } else if (multiplier != config_.receive_multiplier) {
    ++stats_.protocol_faults;
    guard_.protocol_fault(GuardSource::kReceiveMultiplier, multiplier, config_.receive_multiplier);
  }
}

void ClientSession::check_positions() noexcept {
  // Every decoded position that can reach a command or the guard's reference, every cycle.
  const MonitoringMessage& m = state_.message;
  if (m.measured_joint_position) {
    guard_.check(*m.measured_joint_position, GuardSource::kMeasured);
  }
  if (m.commanded_joint_position) {
    guard_.check(*m.commanded_joint_position, GuardSource::kCommanded);
  }
  if (m.ipo_joint_position) {
    guard_.check(*m.ipo_joint_position, GuardSource::kIpo);
  }
}

// The kernel's receive stamp of the datagram just read (SIOCGSTAMPNS: CLOCK_REALTIME; the first
// call only switches stamping on and fails) against the realtime clock now: how long the datagram
// waited for this thread. One system call, no allocation: fit for the cycle path.
void ClientSession::account_pickup() noexcept {
  timespec stamp{};
  if (::ioctl(socket_.native_handle(), SIOCGSTAMPNS, &stamp) != 0) {
    return;
  }
  timespec now{};
  ::clock_gettime(CLOCK_REALTIME, &now);
  const std::int64_t stamp_ns =
      static_cast<std::int64_t>(stamp.tv_sec) * 1'000'000'000 + stamp.tv_nsec;
  const std::int64_t waited =
      static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec - stamp_ns;
  // The arrivals' own gaps, on the kernel's clock: what the controller (or the network) missed,
  // whatever this thread was doing meanwhile.
  if (last_stamp_ns_ && stamp_ns > *last_stamp_ns_ && config_.send_period_ms != 0) {
    const double ratio = static_cast<double>(stamp_ns - *last_stamp_ns_) /
                         (1e6 * static_cast<double>(config_.send_period_ms));
    stats_.missed_arrivals += periods_missed(ratio);
  }
  last_stamp_ns_ = stamp_ns;
  if (waited < 0) {
    return;  // the realtime clock was stepped back
  }
  stats_.pickup.add(waited);
  if (static_cast<double>(waited) > config_.late_margin * 1e6 * config_.send_period_ms) {
    ++stats_.late_pickup;
    // Busy or held off: what this thread ran since its last cycle, against the wait.
    if (cpu_after_cycle_ns_ != 0 && 2 * (thread_cpu_ns() - cpu_after_cycle_ns_) >= waited) {
      ++stats_.late_pickup_busy;
    }
  }
}

void ClientSession::account_timing(Clock::time_point received, std::uint32_t period_ms) noexcept {
  const std::uint32_t sequence = state_.message.header.sequence;
  if (last_sequence_ && sequence != *last_sequence_ + 1) {
    ++stats_.sequence_gaps;
    if (sequence > *last_sequence_) {
      stats_.lost_messages += sequence - *last_sequence_ - 1;
    }
  }
  last_sequence_ = sequence;
  if (last_receive_) {
    const std::int64_t interval =
        std::chrono::duration_cast<std::chrono::nanoseconds>(received - *last_receive_).count();
    stats_.period.add(interval);
    if (period_ms != 0) {
      const double period_ns = 1e6 * period_ms;
      const double ratio = static_cast<double>(interval) / period_ns;
      if (ratio > 1.0 + config_.late_margin) {
        ++stats_.late_arrival;
      }
      stats_.missed_cycles += periods_missed(ratio);
    }
  }
  last_receive_ = received;
}

void ClientSession::account_state(const ConnectionInfo& connection) noexcept {
  const SessionState before = stats_.session_state;
  const SessionState now = connection.session_state;
  if (now != before) {
    ++stats_.state_changes;
    if (before == SessionState::kCommandingActive) {
      ++stats_.commanding_ended;
      stats_.commanding_ended_to = now;
      stats_.commanding_ended_quality = connection.quality;
    }
    if (now == SessionState::kCommandingActive) {
      ++stats_.commanding_sessions;
      entering_active_ = true;
    }
  }
  if (connection.quality < stats_.quality) {
    ++stats_.quality_drops;
  }
  stats_.session_state = now;
  stats_.quality = connection.quality;
  stats_.send_period_ms = connection.send_period_ms.value_or(0);
  stats_.receive_multiplier = connection.receive_multiplier.value_or(0);
}

void ClientSession::track_robot() noexcept {
  // The interpolator's position, else the measured one (§3.7); an unsafe one is not taken.
  const MonitoringMessage& m = state_.message;
  if (m.ipo_joint_position) {
    guard_.track(*m.ipo_joint_position, GuardSource::kIpo);
  } else if (m.measured_joint_position) {
    guard_.track(*m.measured_joint_position, GuardSource::kMeasured);
  }
}

void ClientSession::build_command(SessionState state,
                                  const std::optional<JointArray>& proposal) noexcept {
  const MonitoringMessage& m = state_.message;
  command_ = CommandMessage{};
  // What a hold sends: the last safe command, or nothing when no safe position was ever seen.
  const auto hold = [this]() -> std::optional<JointArray> {
    if (guard_.has_reference()) {
      return guard_.last_safe();
    }
    return std::nullopt;
  };
  switch (state) {
    case SessionState::kIdle:
      return;
    case SessionState::kMonitoringWait:
    case SessionState::kMonitoringReady:
      if (m.measured_joint_position) {
        guard_.track(*m.measured_joint_position, GuardSource::kMeasured);
      }
      // 1.x LBRClient::monitor() answers with the commanded positions, 2.x with the header only
      // (§3.7). The echo is checked like every other position (check_positions()).
      if (!uses_schema_2(config_.version)) {
        command_.joint_position = guard_.stopped() ? hold() : m.commanded_joint_position;
      }
      return;
    case SessionState::kCommandingWait:
      // Mirror the interpolator until commanding starts (§3.7); it is also the guard's reference.
      // An unsafe position is not taken (it stops the guard): the last safe one is sent instead.
      track_robot();
      command_.joint_position = hold();
      return;
    case SessionState::kCommandingActive:
      // The first command's step is measured from where the interpolator is when commanding starts
      // (the mirrored position when COMMANDING_WAIT came first), or after an acknowledged stop.
      if ((entering_active_ || retrack_) && !guard_.stopped()) {
        track_robot();
      }
      entering_active_ = false;
      retrack_ = false;
      if (guard_.has_reference()) {
        command_.joint_position = guard_.apply(proposal);
      }
      ++stats_.commands_sent;
      return;
  }
}

void ClientSession::send(Clock::time_point received, std::uint32_t period_ms) noexcept {
  command_.header = {kCommandMessageId, sequence_++, state_.message.header.sequence};
  const EncodeResult encoded = encode_command(command_, config_.version, tx_);
  if (!encoded) {
    ++stats_.send_errors;
    return;
  }
  error_code ec;
  if (sink_ != nullptr) {
    sink_->send_datagram({tx_.data(), *encoded});
  } else {
    socket_.send_to(asio::buffer(tx_.data(), *encoded), reply_to_, 0, ec);
  }
  const Clock::time_point sent = Clock::now();
  if (tap_ != nullptr && !ec) {
    tap_->datagram(true, {tx_.data(), *encoded}, sent);
  }
  if (ec) {
    ++stats_.send_errors;
  } else {
    ++stats_.replies;
  }
  const std::int64_t handler_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(sent - received).count();
  stats_.handler.add(handler_ns);
  if (period_ms != 0 && static_cast<double>(handler_ns) > config_.late_margin * 1e6 * period_ms) {
    ++stats_.late_handler;
  }
}

}  // namespace palpa::fri
