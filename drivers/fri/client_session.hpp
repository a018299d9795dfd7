// The FRI client session: a UDP socket whose receive handler is palpa's clock
// (docs/architecture.md, "Data flow"). Per monitoring message it decodes, hands the robot state to
// the explorer's hook, passes the hook's command through the guard, encodes and sends the answer —
// without allocating, blocking, throwing, logging or formatting. Session states are handled as the
// KUKA SDK does (protocols.md §3.7).
#pragma once

#include <Eigen/Core>

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>

#include "drivers/fri/codec.hpp"
#include "drivers/fri/command_guard.hpp"
#include "drivers/fri/cycle_stats.hpp"
#include "drivers/fri/handler_memory.hpp"
#include "drivers/fri/messages.hpp"
#include "drivers/transport/datagram_sink.hpp"
#include "palpa/asio.hpp"

namespace palpa::fri {

// What the explorer sees each cycle. Valid only during the call.
struct RobotState {
  MonitoringMessage message;  // everything the controller sent
  SessionState session_state = SessionState::kIdle;
  Quality quality = Quality::kPoor;
  double sample_time = 0.0;  // s between monitoring messages: the configured send period
  std::chrono::steady_clock::time_point received_at;
  // R_b→g from the measured joint positions (robot/kinematics.hpp), when they were sent.
  std::optional<Eigen::Matrix3d> grasp_rotation;
  // Why the guard stopped the exploration; while stopped the session holds the last safe command
  // and ignores the hook's commands until CommandGuard::clear_stop().
  GuardStop guard_stop = GuardStop::kNone;
  GuardStopDetail guard_stop_detail;  // joint, value and limit of the stop (describe() formats it)
  // No controller address configured: the session monitors and never commands (the guard holds).
  bool monitor_only = false;
};

// Implemented by the daemon's explorer. Called in the receive handler for every non-IDLE monitoring
// message, so it must not allocate, block, throw, log or format.
class ExplorerHook {
 public:
  virtual ~ExplorerHook() = default;
  // The next joint position command (rad), used in COMMANDING_ACTIVE only; nullopt holds the last
  // safe command.
  virtual std::optional<JointArray> on_cycle(const RobotState& state) noexcept = 0;
};

struct ClientConfig {
  asio::ip::udp::endpoint local{asio::ip::address_v4::any(), 30200};  // §3.1 default port
  // With a controller address, datagrams from anyone else are dropped, as the SDK's connect() does;
  // the controller's port defaults to the client's own port number (§3.1). Without one the session
  // only monitors: any sender could otherwise move the robot, so the guard never takes a command.
  std::optional<asio::ip::address> controller_address;
  std::optional<std::uint16_t> controller_port;
  Version version = Version::k1;
  // The robot application's FRI send period and receive multiplier (fri.send_period_ms,
  // fri.receive_multiplier). A monitoring message that says otherwise is a protocol fault that
  // stops the guard; the guard's step time is their product (guard.step_time is set from them).
  std::uint32_t send_period_ms = 1;
  std::uint32_t receive_multiplier = 1;
  GuardConfig guard;
  // A cycle is late when receive → send takes more than late_margin × send period, or when the
  // message comes more than (1 + late_margin) × send period after the previous one.
  double late_margin = 0.5;
  Eigen::Matrix3d rotation_flange_grasp = Eigen::Matrix3d::Identity();  // R_f→g
};

class ClientSession {
 public:
  // Throws std::invalid_argument for a bad configuration (start-up only).
  ClientSession(asio::io_context& io, const ClientConfig& config, ExplorerHook& hook);
  ClientSession(const ClientSession&) = delete;
  ClientSession& operator=(const ClientSession&) = delete;

  // Opens and binds the socket (throws boost::system::system_error if that fails) and starts
  // receiving.
  void start();
  void stop() noexcept;

  asio::ip::udp::endpoint local_endpoint() const;

  // Replay seam (capture/replay_session.hpp). With a sink, answers go to the sink instead
  // of the socket (nullptr: the socket again). inject() runs one datagram through the receive
  // handler's path as if it had come from `from` at `received`, without a socket and whether or not
  // start() was called; neither allocates.
  void set_datagram_sink(transport::DatagramSink* sink) noexcept { sink_ = sink; }
  void inject(std::span<const std::uint8_t> datagram, const asio::ip::udp::endpoint& from,
              std::chrono::steady_clock::time_point received) noexcept;
  // Sees every datagram received (before it is decoded) and sent, e.g. for a capture recorder.
  // Called on the cycle path: must not allocate, block or throw. nullptr: none.
  class DatagramTap {
   public:
    virtual ~DatagramTap() = default;
    virtual void datagram(bool sent, std::span<const std::uint8_t> bytes,
                          std::chrono::steady_clock::time_point when) noexcept = 0;
  };
  void set_tap(DatagramTap* tap) noexcept { tap_ = tap; }

  // The cell's other devices, whose input a cycle must see when it arrived ahead of its datagram
  // (docs/fri.md, "Client cycle"). Before each datagram is read, while waiting() says a device
  // session has input not handled yet (bytes not read, a completion posted and not run), the io
  // thread is given another turn (the datagram stays in the socket); at most kReadFirstTurns turns
  // per datagram, so that a device that sends without pause cannot hold the answer back. Called on
  // the cycle path: must not allocate, block or throw. nullptr: none.
  class ReadFirst {
   public:
    virtual ~ReadFirst() = default;
    virtual bool waiting() noexcept = 0;
  };
  static constexpr int kReadFirstTurns = 16;
  void set_read_first(ReadFirst* devices) noexcept { read_first_ = devices; }

  // Replay of a capture that begins in the middle of a session (a run's capture): what the
  // session's answers depend on besides the datagrams, taken between two cycles when recording
  // starts and restored before the first injected datagram, so the replayed answers are the
  // recorded ones byte for byte.
  struct ResumePoint {
    std::uint32_t sequence = 0;      // the next own sequenceCounter
    std::uint32_t send_counter = 0;  // messages since the last answer (receiveMultiplier)
    SessionState state = SessionState::kIdle;
    JointArray reference{};  // the guard's last safe command
  };
  ResumePoint resume_point() const noexcept;
  void resume(const ResumePoint& point) noexcept;

  const CycleStats& stats() const noexcept { return stats_; }
  const CommandGuard& guard() const noexcept { return guard_; }
  // The operator acknowledged the guard stop (on the io thread): commands are accepted again, and
  // the guard's reference is taken afresh from the robot on the next commanding cycle.
  void clear_guard_stop() noexcept;
  std::uint64_t handler_fallback_allocations() const noexcept {
    return receive_memory_.fallback_allocations();
  }

 private:
  struct ReceiveHandler {
    ClientSession* self;
    using allocator_type = HandlerAllocator<ReceiveHandler>;
    allocator_type get_allocator() const noexcept { return allocator_type(self->receive_memory_); }
    // Asio's error_code overloads throw only on allocation failure: then ending the process is
    // right.
    // NOLINTNEXTLINE(bugprone-exception-escape)
    void operator()(const error_code& ec) const noexcept { self->on_readable(ec); }
    // Posted: the turn given to device bytes read first (ReadFirst).
    // NOLINTNEXTLINE(bugprone-exception-escape)
    void operator()() const noexcept { self->on_readable(error_code{}); }
  };

  void arm() noexcept;
  // Asio's error_code overloads throw only on allocation failure: then ending the process is
  // right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  void on_readable(const error_code& ec) noexcept;
  // The receive loop: reads and runs datagrams until none waits; it may hand the turn to device
  // input (ReadFirst) by posting its handler. False: it stopped for device input, and the wait
  // must not be re-armed.
  bool drain() noexcept;
  void process(std::size_t bytes, std::chrono::steady_clock::time_point received) noexcept;
  bool from_controller() const noexcept;
  void cycle(std::chrono::steady_clock::time_point received) noexcept;
  void account_timing(std::chrono::steady_clock::time_point received,
                      std::uint32_t send_period_ms) noexcept;
  void account_pickup() noexcept;
  void account_state(const ConnectionInfo& connection) noexcept;
  void check_connection(const ConnectionInfo& connection) noexcept;
  void check_positions() noexcept;
  void build_command(SessionState state, const std::optional<JointArray>& proposal) noexcept;
  void track_robot() noexcept;
  void send(std::chrono::steady_clock::time_point received, std::uint32_t send_period_ms) noexcept;

  ClientConfig config_;
  ExplorerHook& hook_;
  CommandGuard guard_;
  asio::ip::udp::socket socket_;
  transport::DatagramSink* sink_ = nullptr;
  DatagramTap* tap_ = nullptr;
  ReadFirst* read_first_ = nullptr;
  int read_first_turns_ = 0;  // turns given to the device bytes ahead of the next datagram
  asio::ip::udp::endpoint sender_;
  asio::ip::udp::endpoint reply_to_;
  std::uint16_t local_port_ = 0;
  bool running_ = false;
  bool entering_active_ = false;
  bool retrack_ = false;  // clear_guard_stop(): take the reference from the robot again
  HandlerMemory receive_memory_;
  // One more byte than the limit, so that an oversized datagram is seen (truncated) and rejected.
  std::array<std::uint8_t, kMaxDatagramSize + 1> rx_{};
  std::array<std::uint8_t, kMaxDatagramSize> tx_{};
  RobotState state_;
  CommandMessage command_;
  std::uint32_t sequence_ = 0;      // own sequenceCounter, from 0 (§3.7)
  std::uint32_t send_counter_ = 0;  // lastSendCounter of §3.7
  std::optional<std::uint32_t> last_sequence_;
  std::optional<std::chrono::steady_clock::time_point> last_receive_;
  std::optional<std::int64_t> last_stamp_ns_;  // the kernel's receive stamp of the last datagram
  // This thread's CPU clock when it last finished a cycle (0: none yet).
  std::int64_t cpu_after_cycle_ns_ = 0;
  CycleStats stats_;
};

}  // namespace palpa::fri
