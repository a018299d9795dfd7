// The WSG 50 client session: one connection to the gripper over any transport, on an io_context,
// with an API the explorer uses without knowing bytes. SI units: m, m/s, N.
//
// Connection states: disconnected (before start(), after shutdown()) → connecting → connected →
// faulted (link lost, a deadline missed, a reply that makes no sense) → connecting again after a
// backoff that doubles from backoff_initial up to backoff_max.
//
// Safety rule: a request that times out, or a reply that makes no sense, never leaves the gripper
// moving unknowingly. The session then sends STOP (when the link can still carry it), fails every
// pending request, closes the link and reports faulted. Closing a TCP link without the disconnect
// announcement also puts a real gripper into FAST STOP (§1.11), which a later motion then reports
// as E_ACCESS_DENIED; the session never acknowledges FAST STOP by itself (acknowledge_fast_stop()).
//
// Once connected the session enables auto-updates (§1.3) of opening width, speed and force every
// update_period_ms and of the system state on change; the latest sample of each is in state(), and
// on_state() sees every one of them in arrival order.
//
// Limits (protocols.md §1.7, 0x32–0x36): with force_ceiling set, every connect (the first and each
// reconnect) sets the gripper's force limit to it and, when soft_limits is set, the soft limits,
// then reads both back. A value read back that differs from the one sent beyond float32 rounding,
// or a refused set/get, leaves state().limits at kFault with limits_fault saying what was asked and
// what was read; the link stays up (dropping it would put a real gripper into FAST STOP, §1.11)
// and the owner must not use the gripper for a run until the next connect verifies them. Every
// force limit sent afterwards (set_force_limit(), grasp()'s, or a raw 0x32 through request()) that
// exceeds the ceiling is clamped to it and counted in state().force_clamps.
//
// Fingertip bytes through the gripper (§1.8, §1.9): when the gripper runs the SUN/REF script, every
// 0xB0–0xB2 response carries one 50-byte fingertip frame; on_tactile() receives each of them as
//   void(int finger, std::span<const std::uint8_t, 50> frame, transport::Clock::time_point
//   received)
// `finger` is SessionConfig::tactile_finger (the script reads one finger; its index is the script's
// configuration). A script that reads both finger ports (palpa's two-port layout, messages.hpp)
// says which frame is which: on_tactile() then receives port 0's and port 1's, in that order. Set
// script_poll_period_ms to have the session send 0xB0 itself, one request outstanding at a time
// (§1.8's synchronous polling), each at least that long after the last and at once on its answer
// when the script is slower; or call script() per tick. With polling configured, the owner may
// pace it by its own clock instead (poll_script_on_cycle(): palpad's FRI cycle); the session's
// pace then waits, and resumes script_cycle_fallback after the last such call.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <variant>

#include "drivers/transport/byte_transport.hpp"
#include "drivers/transport/can_transport.hpp"
#include "drivers/transport/serial_transport.hpp"
#include "drivers/transport/tcp_transport.hpp"
#include "drivers/transport/udp_transport.hpp"
#include "drivers/wsg50/messages.hpp"
#include "palpa/asio.hpp"
#include "palpa/result.hpp"

namespace palpa::wsg50 {

using Timestamp = transport::Clock::time_point;

enum class ConnectionState { kDisconnected, kConnecting, kConnected, kFaulted };
std::string_view connection_state_name(ConnectionState s);

// TCP by default (§5); UDP, serial and CAN selectable.
using TransportConfig = std::variant<transport::TcpOptions, transport::UdpOptions,
                                     transport::SerialOptions, transport::CanOptions>;
std::shared_ptr<transport::ByteTransport> make_transport(asio::io_context& io,
                                                         const TransportConfig& config);

struct SessionConfig {
  TransportConfig transport = transport::TcpOptions{};
  std::chrono::milliseconds connect_timeout{2000};
  std::chrono::milliseconds request_timeout{1000};  // until the first answer
  std::chrono::milliseconds motion_timeout{20000};  // from E_CMD_PENDING until the final answer
  std::chrono::milliseconds backoff_initial{100};
  std::chrono::milliseconds backoff_max{5000};
  bool reconnect = true;
  std::uint16_t update_period_ms = 10;      // width, speed, force auto-updates; 0: none
  std::uint16_t state_period_ms = 50;       // system-state auto-update, sent on change; 0: none
  std::uint16_t script_poll_period_ms = 0;  // 0xB0 polling by the session; 0: none
  // Polling paced by poll_script_on_cycle(): the session's own pace resumes this long after the
  // last call (steady clock: no cycles come, e.g. no FRI stream yet).
  std::chrono::milliseconds script_cycle_fallback{50};
  int tactile_finger = 0;
  std::size_t max_payload = kDefaultMaxPayload;
  // N: set on every connect, read back, and the ceiling of every force limit sent; unset: the
  // session neither sets nor clamps the gripper's force limit.
  std::optional<double> force_ceiling;
  // m (minus, plus): set on every connect and read back; needs force_ceiling. Unset: the session
  // leaves the gripper's soft limits as they are.
  std::optional<std::pair<double, double>> soft_limits;
};

// Where the limits of SessionConfig stand on the current connection.
enum class LimitsState {
  kNotConfigured,  // no force_ceiling: nothing to verify
  kPending,        // set and being read back (or not connected)
  kVerified,       // read back equal to what was sent
  kFault,          // refused, or read back different: limits_fault says which
};
std::string_view limits_state_name(LimitsState s);
// Which limit a limits fault is about (the owner names its configuration key).
enum class LimitItem { kNone, kForceLimit, kSoftLimitMinus, kSoftLimitPlus };

struct Sample {
  double value = 0;  // SI
  Timestamp received{};
  std::uint64_t sequence = 0;  // samples of this quantity received so far; 0: none yet
};

struct GripperState {
  ConnectionState connection = ConnectionState::kDisconnected;
  Sample width;                       // m
  Sample speed;                       // m/s, positive opens
  Sample force;                       // N
  std::optional<SystemState> system;  // the latest system-state flags (§1.5)
  Timestamp system_received{};
  bool fast_stop =
      false;  // SF_FAST_STOP in the latest system state, or E_ACCESS_DENIED seen on motion
  std::uint64_t connects = 0;  // successful connects so far
  std::string last_fault;      // why the session last went to faulted
  LimitsState limits = LimitsState::kNotConfigured;
  LimitItem limits_fault_item = LimitItem::kNone;
  std::string limits_fault;           // "force limit: asked 20 N, read back 15 N"
  std::optional<double> force_limit;  // N, as last read back
  std::optional<std::pair<double, double>> soft_limits;  // m, as last read back
  std::uint64_t force_clamps = 0;  // force limits clamped to force_ceiling before sending
};

// What changed when on_state() is called.
enum class StateChange { kConnection, kWidth, kSpeed, kForce, kSystemState, kLimits };

struct GripperError {
  enum class Kind {
    kStatus,        // the gripper answered with an error status (status, command)
    kTimeout,       // no (final) answer within the deadline
    kNotConnected,  // the session is not connected
    kProtocol,      // a reply that makes no sense (wrong length, pending where none is allowed, bad
                    // CRC)
    kTransport,     // the link failed while the request was pending
    kShutdown,      // the session is shutting down
    kInvalidArgument,  // rejected before sending (not finite, negative speed, an id the session
                       // owns)
  };
  Kind kind = Kind::kStatus;
  CommandId command{};
  StatusCode status = StatusCode::kSuccess;  // meaningful for kStatus
  std::string message;
  std::string describe()
      const;  // "grasp (0x25): E_CMD_FAILED" / "move (0x21): timeout after 20000 ms"
};

template <class T>
using GripperResult = Result<T, GripperError>;

using Done = std::function<void(GripperResult<void>)>;
using ResponseHandler = std::function<void(GripperResult<Response>)>;
using StateHandler = std::function<void(const GripperState&, StateChange)>;
using TactileHandler = std::function<void(
    int finger, std::span<const std::uint8_t, kTactileFrameSize> frame, Timestamp received)>;

class Session {
 public:
  // `transport` overrides the one config.transport describes (tests, replay).
  Session(asio::io_context& io, SessionConfig config,
          std::shared_ptr<transport::ByteTransport> transport = nullptr);
  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  void start();
  // Sends the disconnect announcement (0x07), closes the link gracefully and stays disconnected.
  void shutdown(std::function<void()> done = {});

  ConnectionState connection_state() const;
  // What the gripper sent has not all been handled: bytes its read has not taken yet (the read
  // runs while connected; a transport that cannot tell has none), a command's completion posted
  // and not run, or a command queued behind a write not complete (it goes when that completes).
  // The FRI cycle has it handled first (fri::ClientSession::ReadFirst).
  bool input_waiting() noexcept;
  const GripperState& state() const;
  void on_state(StateHandler handler);
  void on_tactile(TactileHandler handler);
  // Taps every byte of the link (recorders); kept across reconnects.
  void set_tap(transport::Tap tap);
  // Tells where each connection's link ended under the session (EOF, reset: recorders).
  void set_end_tap(transport::EndTap tap);

  // Motion commands complete with the final status (after E_CMD_PENDING).
  void homing(Done done);
  void move(double width, double speed, Done done);
  // Sets the force limit first when one is given (clamped to force_ceiling), then grasps.
  void grasp(double width, double speed, std::optional<double> force_limit, Done done);
  void release(double width, double speed, Done done);
  void stop(Done done);
  void set_force_limit(double force, Done done);
  void acknowledge_fast_stop(Done done);
  // Any command of §1.7/§1.8. Get-commands whose auto-update the session runs are refused
  // (kInvalidArgument): their values are in state().
  void request(Request request, ResponseHandler handler);
  // The owner's clock asks for the script's next frame (script polling configured): sends the
  // 0xB0 unless one is on its way, the session is not connected or no script runs. True when sent.
  // From the first call on, the session's own pace waits until script_cycle_fallback has passed
  // since the last call.
  bool poll_script_on_cycle();
  void script(Request script_request, ResponseHandler handler) {
    request(std::move(script_request), std::move(handler));
  }

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace palpa::wsg50
