// The cell as palpad drives it: the FRI client session (the clock), the WSG 50 session and both
// fingertip sensors, built from the configuration and run on the one io_context. A device that is
// absent or fails keeps reconnecting and shows its state in `status`; it never stops the daemon.
// A cycle sees every gripper and fingertip byte that arrived ahead of its monitoring message: the
// FRI session has those read first (fri::ClientSession::ReadFirst, docs/fri.md "Client cycle").
//
// Every byte each device exchanges can be handed to a capture recorder (set_recorder), from the
// sessions' taps, on their own thread, without allocating. A run's capture begins with the WSG 50's
// and the fingertips' connection prologues and the run from a frame boundary on (capture/gate.hpp),
// so that `palpad --replay` can start the sessions from scratch on it.
//
// The replay seam: the second constructor builds the same sessions over a transport::ReplaySet's
// endpoints instead of the devices (docs/capture.md, "palpad --replay").
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "capture/gate.hpp"
#include "capture/recorder.hpp"
#include "capture/replay_session.hpp"
#include "config/config.hpp"
#include "daemon/cell/cycle_pacer.hpp"
#include "daemon/cell/session_options.hpp"
#include "drivers/fri/client_session.hpp"
#include "drivers/tactile/finger.hpp"
#include "drivers/tactile/lockstep_session.hpp"
#include "drivers/wsg50/session.hpp"
#include "palpa/asio.hpp"

namespace palpa::daemon {

class Cell : private fri::ClientSession::DatagramTap, private fri::ClientSession::ReadFirst {
 public:
  // Builds every session from the configuration; throws ConfigError (start-up only).
  Cell(asio::io_context& io, const Config& config, fri::ExplorerHook& hook);
  // The same cell on a replay (palpad --replay): no socket, no device; start() attaches the FRI
  // session to the replay and connects the others to its streams.
  Cell(asio::io_context& io, const Config& config, fri::ExplorerHook& hook,
       transport::ReplaySet replay);
  ~Cell() override;
  Cell(const Cell&) = delete;
  Cell& operator=(const Cell&) = delete;

  // Binds the FRI socket (an error: the port is taken) and starts every session connecting.
  Status start();
  // Closes every session; the pending handlers run on the io_context afterwards.
  void stop();

  fri::ClientSession& arm() { return *arm_; }
  const fri::ClientSession& arm() const { return *arm_; }
  wsg50::Session& gripper() { return *gripper_; }
  const wsg50::Session& gripper() const { return *gripper_; }
  tactile::TactileFinger& finger(std::size_t index) { return *fingers_[index]; }
  const tactile::TactileFinger& finger(std::size_t index) const { return *fingers_[index]; }
  const std::string& finger_name(std::size_t index) const;
  // The WSG 50 refuses motion until it is homed (E_NOT_INITIALIZED): the cell homes it once it is
  // connected, after every (re)connection.
  // Homed, and its limits (gripper.force_limit, soft limits) read back as configured.
  bool gripper_ready() const;
  // The chunks the WSG 50 session has read (its transport's reads, live or replayed): where in the
  // exchange a gripper answer came (exploration/gripper_completions.hpp).
  std::uint64_t gripper_reads() const { return gripper_reads_; }
  // Acknowledges the WSG 50's FAST STOP or fault (command 0x24) and then, if it is not homed, homes
  // it as after a connection (homing opens the fingers: the caller checks that nothing is held).
  // `done` hears the outcome, with the gripper's error where one step failed.
  void acknowledge_gripper_fault(std::function<void(Status)> done);

  // A run's capture: the WSG 50's and the fingertips' connection prologues go to this recorder at
  // once, then every exchange from the next frame boundary on (null: none). Call it between two
  // cycles (io_context thread). The recorder must outlive its use: set_recorder(nullptr) before
  // closing it.
  void set_recorder(capture::Recorder* recorder);
  // The run's capture ends with the answer to this cycle (call it on the cycle):
  // set_recorder(nullptr) once the FRI session has sent it, in the same handler, so that nothing
  // the io_context runs between this cycle and the next handler is in the capture (a replay stops
  // comparing there too).
  void end_recording_after_answer() { end_after_answer_ = true; }

  // Both fingertips re-estimate their bias (protocols.md §2.6: discard 10, average 100) from the
  // frame answering their next request on; a wsg_script finger from its next frame.
  void restart_biases();
  // The bias restarted by restart_biases() is complete (a new finger: its first bias).
  bool bias_fresh(std::size_t index) const;

  // What the FRI session's answers depend on at this point (for the capture's run note), and its
  // restoration before a replay starts.
  fri::ClientSession::ResumePoint fri_resume_point() const { return arm_->resume_point(); }
  void resume_fri(const fri::ClientSession::ResumePoint& point) { arm_->resume(point); }

  // Device sections of `status` (off the cycle path).
  nlohmann::json arm_status() const;
  nlohmann::json gripper_status() const;
  nlohmann::json finger_status(std::size_t index) const;

 private:
  void datagram(bool sent, std::span<const std::uint8_t> bytes,
                std::chrono::steady_clock::time_point when) noexcept override;
  // The gripper's and the fingertips' input a cycle has handled first (docs/fri.md, "Client
  // cycle").
  bool waiting() noexcept override;
  void record(capture::Device device, capture::Direction direction,
              std::chrono::steady_clock::time_point when,
              std::span<const std::uint8_t> bytes) noexcept;
  void gated(capture::CaptureGate& gate, capture::Direction direction,
             std::chrono::steady_clock::time_point when,
             std::span<const std::uint8_t> bytes) noexcept;
  // The device ended the link (EOF, reset) under its session: into the run's capture.
  void record_end(capture::Device device, capture::LinkEnd end,
                  std::chrono::steady_clock::time_point when) noexcept;
  void build(std::optional<transport::ReplaySet> replay, fri::ExplorerHook& hook);
  void home_gripper(std::function<void(Status)> done);
  void log_gripper_limits(const wsg50::GripperState& s);
  capture::Timestamp wall(std::chrono::steady_clock::time_point when) const noexcept;

  asio::io_context& io_;
  Config config_;
  std::unique_ptr<CyclePacer> pacer_;  // the FRI session's hook: fingertips paced by the cycle
  std::unique_ptr<fri::ClientSession> arm_;
  std::unique_ptr<wsg50::Session> gripper_;
  std::array<std::shared_ptr<tactile::TactileFinger>, 2> fingers_;
  std::array<std::shared_ptr<tactile::LockstepSession>, 2>
      lockstep_;  // null for wsg_script fingers
  std::atomic<capture::Recorder*> recorder_{nullptr};
  // The WSG 50 and the two fingertips: their prologues and run gates.
  capture::CaptureGate gripper_gate_{capture::Device::kWsg50, capture::GateKind::kWsg50};
  std::array<capture::CaptureGate, 2> finger_gates_{
      capture::CaptureGate{capture::Device::kFinger1, capture::GateKind::kFinger},
      capture::CaptureGate{capture::Device::kFinger2, capture::GateKind::kFinger}};
  std::array<bool, 2> bias_pending_{};
  std::optional<transport::ReplaySet> replay_;
  // steady_clock → system_clock for capture timestamps, fixed at construction.
  std::chrono::system_clock::duration steady_to_system_{};
  bool started_ = false;
  bool gripper_homed_ = false;
  std::uint64_t gripper_reads_ = 0;
  bool end_after_answer_ = false;
  bool gripper_homing_ = false;
  std::string homing_error_;
};

}  // namespace palpa::daemon
