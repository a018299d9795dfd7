// The cycle bridge: where the FRI cycle meets the run (docs/architecture.md, "Data flow"). The FRI
// receive handler calls on_cycle(), which builds the explorer's input from the latest device
// samples, runs one explorer cycle and returns its joint target to the command guard. What the
// explorer asks for on that path (gripper commands, phase notes, progress, phase ends, the end of
// the run) is only noted in the preallocated mailbox; one posted handler with preallocated memory
// (the wake handler) hands it to the run controller right after the cycle. The gripper commands are
// sent from there, and their completions come back at the cycle the capture fixes
// (gripper_completions.hpp). A running run's samples and events go to the store from the cycle.
//
// io_context thread only. The cycle path (on_cycle and the explorer's callbacks) never allocates,
// blocks, throws, logs or formats.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "config/config.hpp"
#include "daemon/cell/cell.hpp"
#include "daemon/cell/run_note.hpp"
#include "daemon/exploration/gripper_completions.hpp"
#include "daemon/exploration/run_state.hpp"
#include "daemon/explorer/explorer.hpp"
#include "drivers/fri/handler_memory.hpp"
#include "palpa/asio.hpp"
#include "store/store.hpp"

namespace palpa::daemon {

class CycleBridge final : public fri::ExplorerHook,
                          public explorer::GripperPort,
                          public explorer::RunSink {
 public:
  // Called by the wake handler, off the cycle, with the mailbox filled.
  class Listener {
   public:
    virtual void on_wake() = 0;

   protected:
    ~Listener() = default;
  };

  struct PhaseNote {
    estimation::EventKind kind = estimation::EventKind::kPhaseStart;
    estimation::Phase phase = estimation::Phase::kContact;
    std::array<char, 160> reason{};  // abort events
  };
  // What the cycle noted for the io thread; the listener reads and clears it.
  struct Mailbox {
    std::array<explorer::GripperCommand, 8> gripper_queue{};
    std::size_t gripper_queued = 0;
    std::array<PhaseNote, 16> phase_notes{};
    std::size_t phase_noted = 0;
    bool progress_dirty = false;
    bool phase_end_pending = false;
    bool finished_pending = false;
    explorer::RunStatus finished_status = explorer::RunStatus::kCompleted;
    std::string finished_reason;  // capacity reserved: assigned on the cycle without allocating
    // The FRI command guard stopped on this cycle (run or not): the io thread publishes it.
    bool guard_stop_pending = false;
    // An explore waits for the cell: its look at the cell is due (every kCellCheck of the stream).
    bool cell_check_due = false;
  };
  // A waiting explore looks at the cell this often, on the FRI stream's clock while it flows (so
  // a lockstep world starts the run at the same cycle every time), on the steady clock when not.
  static constexpr std::chrono::milliseconds kCellCheck{100};

  CycleBridge(asio::io_context& io, const Config& config, RunState& state, Listener& listener);
  CycleBridge(const CycleBridge&) = delete;
  CycleBridge& operator=(const CycleBridge&) = delete;
  // The cell and the explorer are built with this bridge as their hook, port and sink.
  void attach(Cell& cell, explorer::Explorer& explorer);
  // The store, once open (before any run).
  void attach_store(store::Store& store);

  // fri::ExplorerHook: the cycle.
  std::optional<fri::JointArray> on_cycle(const fri::RobotState& state) noexcept override;
  // explorer::GripperPort (called from the cycle).
  void command(const explorer::GripperCommand& command) noexcept override;
  // explorer::RunSink (called from the cycle).
  void sample(const estimation::Sample& sample) noexcept override;
  void event(const estimation::Event& event) noexcept override;
  void progress(const explorer::Progress& progress) noexcept override;
  void phase_ended(estimation::Phase phase) noexcept override;
  void finished(const explorer::RunOutcome& outcome) noexcept override;

  // Posts the wake handler unless it is pending.
  void wake() noexcept;
  Mailbox& mailbox() noexcept { return mailbox_; }
  // Off the cycle: sends the gripper commands the cycle queued, and empties the queue.
  void send_gripper_commands();
  // What the explorer recorded while the run was being created, into the store in its order, now
  // that the run has its id.
  void store_recorded(const estimation::Trace& trace);

  // The run note's cycle bookkeeping: the run clock and the FRI quality's low time.
  void note_into(RunNote& note) const;
  // palpad --replay: the bookkeeping as the capture's run note says.
  void resume(const RunNote& note);

  std::uint64_t cycles() const noexcept { return cycles_; }
  fri::SessionState session_state() const noexcept { return session_state_; }
  bool gripper_busy() const noexcept { return gripper_busy_ > 0; }
  std::uint64_t store_dropped() const noexcept { return store_dropped_; }
  std::size_t gripper_dropped() const noexcept { return gripper_dropped_; }

 private:
  struct WakeHandler {
    CycleBridge* self;
    using allocator_type = fri::HandlerAllocator<WakeHandler>;
    allocator_type get_allocator() const noexcept { return allocator_type(self->wake_memory_); }
    void operator()() const {
      self->wake_posted_ = false;
      self->listener_.on_wake();
    }
  };

  void run_gripper_command(const explorer::GripperCommand& command);
  void hand_over_gripper_done(std::uint32_t id, bool ok, std::string_view message);

  asio::io_context& io_;
  const Config& config_;
  RunState& state_;
  Listener& listener_;
  Cell* cell_ = nullptr;
  explorer::Explorer* explorer_ = nullptr;
  store::Store* store_ = nullptr;

  fri::HandlerMemory wake_memory_;
  bool wake_posted_ = false;
  Mailbox mailbox_;
  std::size_t gripper_dropped_ = 0;
  std::uint64_t store_dropped_ = 0;

  double clock_ = 0.0;  // s, the run clock: the sum of the FRI sample times
  // The latest measured joints that were all finite: a message with a NaN or infinite joint (the
  // guard stops on it, issue 16) never becomes the position the explorer holds or plans from.
  estimation::JointVector last_finite_q_ = estimation::JointVector::Zero();
  bool guard_stopped_ = false;               // the guard's state on the previous cycle
  std::optional<double> quality_low_since_;  // run clock since the FRI quality is below the minimum
  std::array<std::uint64_t, 2> finger_seq_{};
  std::array<double, 2> finger_seen_{};  // run clock when the finger's latest sample was first seen
  int gripper_busy_ = 0;
  GripperCompletions
      gripper_completions_;  // answered commands, until the cycle that hands them over
  std::uint64_t cycles_ = 0;
  std::uint64_t cell_check_cycles_ = 1;                         // kCellCheck in FRI cycles
  fri::SessionState session_state_ = fri::SessionState::kIdle;  // of the latest monitoring message
};

}  // namespace palpa::daemon
