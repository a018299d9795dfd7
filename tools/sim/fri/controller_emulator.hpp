// The controller side of KUKA FRI for tests, benchmarks and palpa-sim: a monitoring message every
// send period to the client, always with connection info (protocols.md §3.3, §3.9); the session
// state machine of §3.7 driven by the quality rule of quality_rating.hpp; joints that follow the
// client's commanded positions within velocity limits. 1.x encoding by default, 2.x / 2.7 framing
// selectable.
//
// Runs on the io_context it is given, single-threaded: call its methods from that context's thread
// (or before it runs). Time is kept in one place, EmulatorClock, whose time_scale lets it run
// faster (or slower) than real time.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>

#include "drivers/fri/cycle_stats.hpp"
#include "drivers/fri/messages.hpp"
#include "palpa/asio.hpp"
#include "tools/sim/fri/quality_rating.hpp"

namespace palpa::sim::fri {

namespace pf = palpa::fri;

// Emulated time: emulated seconds = real seconds × time_scale since start.
class EmulatorClock {
 public:
  using Real = std::chrono::steady_clock;

  explicit EmulatorClock(double time_scale);
  void restart() noexcept;
  Real::time_point real_now() const noexcept { return Real::now(); }
  double now() const noexcept;                                  // emulated seconds since restart
  double emulated(Real::duration real) const noexcept;          // a real span in emulated seconds
  Real::duration real(double emulated_seconds) const noexcept;  // an emulated span in real time
  double time_scale() const noexcept { return scale_; }

 private:
  double scale_;
  Real::time_point start_;
};

class ControllerEmulator;

struct EmulatorConfig {
  asio::ip::udp::endpoint bind{asio::ip::make_address_v4("127.0.0.1"), 0};
  asio::ip::udp::endpoint client;  // where monitoring messages go; answers are taken only from it
  // An open, unbound IPv4 UDP socket that start() binds to `bind` instead of opening its own (the
  // emulator owns it from then on): palpa-sim's --fri-endpoint netns creates it inside another
  // network namespace (network_namespace.hpp). -1: the emulator opens one here.
  int socket_fd = -1;
  std::uint32_t send_period_ms = 1;  // 1 … 10
  std::uint32_t receive_multiplier = 1;
  pf::Version version = pf::Version::k1;
  pf::JointArrayEncoding joint_encoding = pf::JointArrayEncoding::kUnpacked;
  double time_scale = 1.0;
  // Lockstep (docs/sim.md "Lockstep"): no timer grid; the next monitoring message goes out as soon
  // as the client has answered the previous one (or at once when no answer is due, with
  // receive_multiplier > 1), and one send period of emulated time passes per message whatever the
  // wall clock does. An answer is then always prompt; none within lockstep_timeout (wall time) is
  // missed, and the next message goes out. time_scale is not used.
  bool lockstep = false;
  std::chrono::milliseconds lockstep_timeout{1000};
  // Lockstep no faster than this × real time (0: as fast as the client answers). A test whose
  // actions are timed on the wall clock (abort once a phase is under way, unplug a cable) keeps
  // lockstep's promise that the client is never late, at a pace its timing can follow.
  double lockstep_max_speed = 0.0;
  // Started held: bound and receiving, but the first monitoring message (and with it the world's
  // time) waits for release(). palpa-sim --start-with-devices holds it until its client has set
  // up the other devices, so that the world starts at the same point of the client's start-up.
  bool start_held = false;
  pf::JointArray initial_joint_position{};
  // rad/s per joint; default the LBR iiwa 7 R800's 98, 98, 100, 130, 140, 180, 180 deg/s.
  pf::JointArray max_joint_speed = iiwa7_max_speed();
  std::uint32_t commanding_wait_cycles = 10;  // COMMANDING_WAIT before COMMANDING_ACTIVE
  QualityRule quality;
  // palpa-sim hooks. timestamp_clock: seconds written into the monitoring messages' timestamp
  // fields (the simulated world's time); unset, the wall clock at start plus the emulated time.
  // on_tick: called once per send period, after the joints stepped and before the message is
  // sent (the simulator brings its world up to date and plays the robot application there).
  // before_send: called with each monitoring message just before it is encoded (palpa-sim's
  // --fri-fault, fault_injection.hpp, edits it there).
  std::function<double()> timestamp_clock;
  std::function<void(ControllerEmulator&)> on_tick;
  std::function<void(pf::MonitoringMessage&)> before_send;

  static pf::JointArray iiwa7_max_speed() noexcept;
};

struct EmulatorStats {
  std::uint64_t sent = 0;  // monitoring messages
  std::uint64_t send_errors = 0;
  std::uint64_t answers = 0;  // command messages decoded from the client
  std::uint64_t prompt = 0, slow = 0, late = 0, missed = 0;  // quality classifications
  std::uint64_t answered_after_missed = 0;
  std::uint64_t reflected_errors = 0;      // reflectedSequenceCounter not a recent, newer sequence
  std::uint64_t client_sequence_gaps = 0;  // client sequenceCounter not previous + 1
  std::uint64_t undecodable = 0;
  std::uint64_t foreign = 0;            // datagrams not from the client
  std::uint64_t commands_applied = 0;   // joint positions taken in COMMANDING_ACTIVE
  std::uint64_t commands_rejected = 0;  // non-finite joint positions, ignored
  std::uint64_t sessions_aborted = 0;   // commanding ended because the quality fell to POOR
  // The emulator's own lateness, counted apart from the client's (a loaded machine can hold up the
  // emulator's thread; the client is not blamed for that):
  std::uint64_t overruns = 0;       // ticks more than one period late: the grid restarts
  std::uint64_t late_sends = 0;     // messages sent more than D/2 after their tick was due
  std::uint64_t held_up_sends = 0;  // answers not rated because send_to itself took over D/2
  std::uint64_t deferred_checks =
      0;                            // due answers checked a tick later: D had not yet passed since
                                    // the first unanswered message left, or this tick was held up
  std::uint64_t held_up_ticks = 0;  // ticks that started more than D/10 after they were due, or
                                    // took over D/10 from the send to their end
  std::uint64_t stalled_answers =
      0;  // answers after D not rated late: in time but for a stall of
          // this thread (a held-up tick) while the answer was on its way
  double max_joint_speed_seen = 0.0;     // max |Δq| / Δt over all joints, rad/s (emulated time)
  pf::Histogram<5000> round_trip{1000};  // send → answer, real time, 1 µs bins up to 5 ms
};

class ControllerEmulator {
 public:
  // Throws std::invalid_argument for a bad configuration.
  ControllerEmulator(asio::io_context& io, const EmulatorConfig& config);
  ControllerEmulator(const ControllerEmulator&) = delete;
  ControllerEmulator& operator=(const ControllerEmulator&) = delete;

  // Binds (throws boost::system::system_error on failure) and starts sending; the session opens.
  void start();
  // The first tick of an emulator started held (config.start_held); nothing otherwise.
  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  void release() noexcept;
  bool held() const noexcept { return held_; }
  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  void stop() noexcept;
  asio::ip::udp::endpoint local_endpoint() const;
  void set_client(const asio::ip::udp::endpoint& client) noexcept { config_.client = client; }

  // The robot application: start an overlay motion (MONITORING_READY → COMMANDING_WAIT → ACTIVE),
  // end it (→ MONITORING_READY), or reopen a session that bad quality closed (IDLE →
  // MONITORING_WAIT).
  void request_motion() noexcept { motion_requested_ = true; }
  void end_motion() noexcept { motion_requested_ = false; }
  void open_session() noexcept;

  pf::SessionState state() const noexcept { return state_; }
  pf::Quality quality() const noexcept { return rating_.quality(); }
  const pf::JointArray& joint_position() const noexcept { return actual_; }
  const pf::JointArray& setpoint() const noexcept { return setpoint_; }
  const EmulatorStats& stats() const noexcept { return stats_; }
  const EmulatorClock& clock() const noexcept { return clock_; }
  // The sequence counter of the next monitoring message (the number sent so far), and the latest
  // message the client answered: where lockstep's input gate places what else the client sends
  // (lockstep_input_gate.hpp).
  std::uint32_t next_sequence() const noexcept { return sequence_; }
  std::optional<std::uint32_t> last_answered() const noexcept { return last_reflected_; }

 private:
  struct Sent {
    std::uint32_t sequence = 0;
    EmulatorClock::Real::time_point
        at;  // just before send_to: what the round trip is measured from
    bool valid = false;
    bool held_up = false;  // after − at above D/2: the client's answer time cannot be judged
  };
  static constexpr std::size_t kSentRing = 1024;

  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  void schedule() noexcept;
  // Lockstep: waits for the answer to the message just sent (or up to lockstep_timeout).
  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  void schedule_lockstep() noexcept;
  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  void lockstep_answered(std::uint32_t reflected) noexcept;
  // The next lockstep tick: at once, or at lockstep_max_speed's pace after the last one.
  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  void next_lockstep_tick(std::uint64_t generation) noexcept;
  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  void tick() noexcept;
  void update_state() noexcept;
  void abort_session() noexcept;
  void step_joints(double dt) noexcept;
  void send_monitoring() noexcept;
  void arm_receive() noexcept;
  // Reads every datagram waiting on the socket, each with the kernel's arrival time.
  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  void drain_answers() noexcept;
  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  void on_answer(std::size_t bytes, std::chrono::steady_clock::time_point arrived) noexcept;

  EmulatorConfig config_;
  EmulatorClock clock_;
  asio::ip::udp::socket socket_;
  asio::io_context& io_;
  asio::steady_timer timer_;
  // Lockstep: tells the wait for the current message from a stale one (its timeout or answer).
  std::uint64_t lockstep_generation_ = 0;
  bool lockstep_waiting_ = false;
  EmulatorClock::Real::time_point next_tick_;
  EmulatorClock::Real::time_point tick_scheduled_;  // when the running tick was due
  // The last intervals this thread was held up: up to a held-up tick from the end of the one
  // before, or from a message's send to the end of its tick.
  struct Stall {
    EmulatorClock::Real::time_point from{}, to{};
  };
  void note_stall(EmulatorClock::Real::time_point from,
                  EmulatorClock::Real::time_point to) noexcept;
  EmulatorClock::Real::duration stalled_within(EmulatorClock::Real::time_point from,
                                               EmulatorClock::Real::time_point to) const noexcept;
  std::array<Stall, 8> stalls_{};
  std::size_t next_stall_ = 0;
  EmulatorClock::Real::time_point last_sent_{};      // send_to of this tick's message returned
  EmulatorClock::Real::time_point last_tick_end_{};  // the previous tick finished
  EmulatorClock::Real::duration real_period_{};
  bool running_ = false;
  bool held_ = false;  // started held, not released yet

  QualityRating rating_;
  pf::SessionState state_ = pf::SessionState::kIdle;
  bool session_open_ = false;
  bool motion_requested_ = false;
  std::uint32_t wait_cycles_ = 0;
  std::uint32_t ticks_since_answer_ = 0;

  std::uint32_t sequence_ = 0;
  std::optional<std::uint32_t> last_client_sequence_;
  std::optional<std::uint32_t> last_reflected_;
  std::optional<std::uint32_t>
      missed_through_;  // answers to sequences up to this one were counted missed
  std::array<Sent, kSentRing> sent_{};

  pf::JointArray actual_{};
  pf::JointArray setpoint_{};
  std::chrono::system_clock::time_point wall_start_;

  std::array<std::uint8_t, pf::kMaxDatagramSize + 1> rx_{};
  std::array<std::uint8_t, pf::kMaxDatagramSize> tx_{};
  asio::ip::udp::endpoint sender_;
  EmulatorStats stats_;
};

}  // namespace palpa::sim::fri
