// A WSG 50 on loopback (protocols.md §1, §1.11, §5): TCP (and optionally UDP and a pseudo-terminal
// standing in for its RS-232 line, §1.1) on 127.0.0.1 with OS-chosen ports, speaking the real
// frames through the driver's codec. Motion commands answer E_CMD_PENDING then their final status;
// auto-updates run at the requested period; a bad CRC is answered E_CHECKSUM_ERROR under the
// received id, an unknown id E_CMD_UNKNOWN; a TCP connection that drops without the disconnect
// announcement puts it into FAST STOP; 0xB0–0xB2 answer with fingertip bytes when a script layout
// is configured, one answer per script_period of the gripper's time (the Lua script's pace).
//
// Runs on the io_context it is given, single-threaded; all time comes from one SimClock.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "drivers/transport/byte_transport.hpp"
#include "drivers/wsg50/messages.hpp"
#include "palpa/asio.hpp"
#include "palpa/result.hpp"
#include "tools/sim/wsg50/finger_model.hpp"
#include "tools/sim/wsg50/sim_clock.hpp"

namespace palpa::sim {

// Which §1.8 script the emulated gripper runs; kNone answers 0xB0–0xB2 with E_CMD_UNKNOWN.
// kTactilePorts is palpa's script reading both finger ports (wsg50::ScriptTactile): `tactile` is
// port 0's fingertip, `tactile_port1` port 1's.
enum class ScriptLayout {
  kNone,
  kMeasure /* NALT, 23 bytes */,
  kTactile /* SUN/REF, 52 bytes */,
  kTactilePorts /* palpa, 102 bytes */
};

// Supplies the 50 fingertip bytes of one 0xB0–0xB2 answer (§1.8, §2.3).
using TactileProvider = std::function<std::array<std::uint8_t, wsg50::kTactileFrameSize>()>;

struct Wsg50EmulatorConfig {
  std::string address = "127.0.0.1";
  std::uint16_t tcp_port = 0;  // 0: chosen by the OS
  bool udp = false;
  std::uint16_t udp_port = 0;
  // The RS-232 line (§1.1) as a pseudo-terminal, raw; a symbolic link to its slave at pty_link
  // when set (replaced on start, removed on stop), as FingerEmulator's.
  bool pty = false;
  std::string pty_link;
  std::size_t max_payload = wsg50::kDefaultMaxPayload;
  bool start_referenced = false;  // true: homing already done
  // How what a client sends is served — its frames and the end of its connection, in the order they
  // came: at once (unset), or handed to this, which runs each later and in order (palpa-sim in
  // lockstep: fri/lockstep_input_gate.hpp). The tap sees the bytes as they arrive either way.
  std::function<void(std::function<void()>)> defer_input;
  bool fast_stop_on_drop = true;  // manual TOC §1.4.2 allows disabling it (§1.11)
  ScriptLayout script = ScriptLayout::kNone;
  TactileProvider tactile;
  TactileProvider tactile_port1;  // kTactilePorts only
  // s of the gripper's time from a script request to its answer, one request after another: the
  // script's real rate, ~50 Hz (protocols.md §2.8, SUN/REF's header comment and launch rate). The
  // fingertip bytes are read at the answer, as the script's last step before cmd.send (§1.8).
  // 0: answered at once.
  double script_period = 0.02;
  double motion_tick = 0.002;  // s of simulated time between motion checks
  double force_limit = 40.0;   // N, at power-up (the real one's default is not in protocols.md)
  double acceleration = 0.5;   // m/s², at power-up
  wsg50::SystemInfo info{1, 2, 0x4100, 12345};
  wsg50::SystemLimits limits{110.0F, 5.0F, 420.0F, 100.0F, 5000.0F, 5.0F, 80.0F, 160.0F};
};

class Wsg50Emulator {
 public:
  // `model` defaults to a KinematicFingerModel; `clock` to a real-time ScaledSteadyClock.
  Wsg50Emulator(asio::io_context& io, Wsg50EmulatorConfig config,
                std::unique_ptr<FingerModel> model = nullptr,
                std::shared_ptr<SimClock> clock = nullptr);
  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  ~Wsg50Emulator();
  Wsg50Emulator(const Wsg50Emulator&) = delete;
  Wsg50Emulator& operator=(const Wsg50Emulator&) = delete;

  // Binds and starts accepting. The error names the address and the step.
  Status start();
  // Closes the listeners and every connection (as if the gripper were switched off).
  void stop();

  std::uint16_t tcp_port() const;
  std::uint16_t udp_port() const;
  const std::string& pty_path() const;    // the link if configured, else the slave's name
  const std::string& pty_device() const;  // the slave's name ("" without a pty)
  std::uint64_t script_requests() const;  // 0xB0–0xB2 received while a script runs
  std::size_t connection_count() const;

  FingerModel& model();
  wsg50::SystemState system_state() const;
  bool fast_stop() const;
  double force_limit() const;  // N; config.force_limit until a client sets it (0x32)
  std::optional<wsg50::SoftLimits> soft_limits() const;  // mm; none until set (0x34), after 0x36
  // Every byte the emulator sends or receives, on any connection (Direction as seen by the
  // gripper).
  void set_tap(transport::Tap tap);
  // Frames with a bad CRC received so far.
  std::uint64_t checksum_errors() const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace palpa::sim
