// The explorer against palpa-sim's world in process: each FRI period the world advances, its
// readings become a CycleInput, the explorer's joint target goes to the world's arm and its gripper
// commands to the world's gripper; gripper completions come back as on_gripper_done. No sockets.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "daemon/explorer/explorer.hpp"
#include "tools/sim/world/catalog.hpp"
#include "tools/sim/world/world.hpp"

namespace palpa::daemon::explorer::test {

// Loads config/catalog.yaml once.
const sim::Catalog& catalog();
sim::WorldConfig world_config_for(const std::string& object, std::uint64_t seed = 7);

// Options matching the world's tool, pad and limits.
ExplorerOptions options_for(const sim::WorldConfig& world);

// Gripper commands applied to the world's gripper; no allocation (fixed table of pending ones).
class SimGripperPort : public GripperPort {
 public:
  explicit SimGripperPort(sim::World& world) : world_(world) {}
  void command(const GripperCommand& c) noexcept override;
  // Reports the commands that have completed (after the world stepped).
  void report(Explorer& explorer);
  std::size_t commands() const { return count_; }
  const GripperCommand& last() const { return last_; }

 private:
  struct Pending {
    std::uint32_t id = 0;
    GripperCommandKind kind = GripperCommandKind::kStop;
    bool active = false;
  };
  sim::World& world_;
  std::array<Pending, 16> pending_{};
  std::size_t count_ = 0;
  GripperCommand last_;
};

// Keeps what the explorer reports; the vectors are reserved so that recording does not allocate.
class RecordingSink : public RunSink {
 public:
  RecordingSink();
  void sample(const estimation::Sample& s) noexcept override;
  void event(const estimation::Event& e) noexcept override;
  void progress(const Progress& p) noexcept override;
  void phase_ended(Phase phase) noexcept override;
  void finished(const RunOutcome& outcome) noexcept override;

  std::size_t samples = 0;
  std::vector<estimation::EventKind> event_kinds;
  std::vector<Phase> ended;
  std::size_t progress_calls = 0;
  double last_fraction = 0.0;
  bool fraction_monotonic = true;
  // Per phase (index: the Phase's value): the largest Progress::steps and step + 1 seen while the
  // phase ran, and whether step + 1 ever passed a known steps.
  std::array<int, 5> max_steps{};
  std::array<int, 5> max_hold{};
  bool hold_within_steps = true;
  std::optional<RunStatus> status;
  std::size_t finished_calls = 0;
};

struct Harness {
  explicit Harness(const sim::WorldConfig& world_config, const ExplorerOptions& options);

  // One FRI period: world steps, input, cycle, target to the arm, gripper completions.
  CycleOutput cycle();
  // Cycles until the run ends or `seconds` of run clock have passed; false on the time-out.
  bool run_until_done(double seconds);
  // Cycles until `until()` holds (checked after each cycle) or the run ended; true if it held.
  bool run_until(const std::function<bool()>& until, double seconds);
  CycleInput input() const;

  sim::World world;
  SimGripperPort port;
  RecordingSink sink;
  Explorer explorer;
  double period = 0.005;  // FRI send period
  std::uint64_t cycles = 0;
  // Faults: applied to each input before the explorer sees it.
  std::function<void(CycleInput&)> tamper;
  CycleInput last_input;
  CycleOutput last_output;
  // Safety figures over every cycle.
  double max_target_step = 0.0;  // rad, between consecutive joint targets
  double max_grip = 0.0;         // N, the world's true grip force
  std::optional<estimation::JointVector> previous_target;
};

}  // namespace palpa::daemon::explorer::test
