// The run's state in palpad, from `explore` to the explorer's stop: one enum and the table of its
// transitions (run_state.cpp), nothing else. It replaced five flags (waiting for the gripper,
// biasing, being created, a run id, the explorer running) whose combinations were implicit.
//
//   kIdle --kCellNotReady--> kWaitingForCell --kCellReady/kCancel--> kIdle
//   kIdle --kBiasStarted--> kBiasing --kCancel--> kIdle
//                           kBiasing --kExplorerStarted--> kCreating
//   kCreating --kRunCreated--> kRunning --kRunEnding--> kEnding --kEndWritten--> kStopping
//   kCreating --kCreationFailed--> kStopping
//   kStopping --kExplorerStopped--> kIdle
//   kCreating, kRunning, kEnding --kExplorerStopped--> the same (the end follows from elsewhere)
//
// kStopping: no run is in the store any more (its end is written, or its creation failed) but the
// explorer may still be running until a cycle carries out its abort; settle() leaves it at once
// when the explorer has stopped already.
//
// Every transition is logged, off the cycle. The one that can happen on the cycle (the explorer
// stopping, RunSink::finished) is applied there without logging and logged by log_noted(), which
// the cycle bridge's wake handler calls. An illegal transition is refused: the state stays, the
// refusal is logged (an error) and counted.
//
// io_context thread only (the FRI cycle runs there too); no Asio.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace palpa::daemon {

enum class RunPhase : std::uint8_t {
  kIdle,            // no run: `explore` is admitted
  kWaitingForCell,  // `explore` came while the cell was not ready (cell_readiness.hpp)
  kBiasing,         // the fingertips re-estimate their bias; the capture has started
  kCreating,        // the explorer runs; the store is creating the run
  kRunning,         // the run has its id in the store
  kEnding,          // the run's end is being estimated and written
  kStopping,        // the run is over in the store; the explorer has yet to stop
};

enum class RunEvent : std::uint8_t {
  kCellNotReady,     // `explore` waits for the cell
  kCellReady,        // the cell is ready: the waiting `explore` starts
  kBiasStarted,      // `explore` admitted (or palpad --replay's run): the biases restart
  kCancel,           // refused or aborted before the explorer started
  kExplorerStarted,  // both biases fresh, the explorer started
  kRunCreated,       // the store gave the run its id
  kCreationFailed,   // the store could not create it (the explorer was told to abort)
  kRunEnding,        // finished, aborted, stream lost or palpad stopping
  kEndWritten,       // the run's end is in the store, its result answered
  kExplorerStopped,  // the explorer is not running (any more)
};

const char* to_string(RunPhase phase) noexcept;
const char* to_string(RunEvent event) noexcept;

// The transition table: where `event` leads from `from`, or nullopt when it is illegal there.
std::optional<RunPhase> next_phase(RunPhase from, RunEvent event) noexcept;

class RunState {
 public:
  RunPhase phase() const noexcept { return phase_; }
  bool is(RunPhase phase) const noexcept { return phase_ == phase; }
  // From `explore` until the explorer stopped: another `explore` and ack_fault are refused.
  bool busy() const noexcept { return phase_ != RunPhase::kIdle; }
  // The run's id in the store: in kRunning and kEnding.
  std::optional<std::int64_t> run_id() const noexcept { return run_id_; }

  // Off the cycle: applies `event` and logs the transition with `why`; false (and logged) when
  // illegal. kRunCreated takes the run's id; kEndWritten forgets it.
  bool apply(RunEvent event, std::string_view why = {});
  bool run_created(std::int64_t id);
  // After kEndWritten or kCreationFailed: leaves kStopping when the explorer is not running.
  void settle(bool explorer_running);

  // On the cycle: as apply(), without logging or allocating; log_noted() logs it later.
  bool apply_on_cycle(RunEvent event) noexcept;
  // Off the cycle: logs what apply_on_cycle() noted.
  void log_noted();

  std::uint64_t refused() const noexcept { return refused_; }

 private:
  struct Noted {
    RunPhase from;
    RunEvent event;
    bool legal;
  };
  bool transition(RunEvent event) noexcept;

  RunPhase phase_ = RunPhase::kIdle;
  std::optional<std::int64_t> run_id_;
  std::uint64_t refused_ = 0;
  std::array<Noted, 8> noted_{};
  std::size_t noted_count_ = 0;
  std::size_t noted_lost_ = 0;
};

}  // namespace palpa::daemon
