// The run state (daemon/exploration/run_state.hpp): every legal transition, every other one
// refused (the state stays), the busy predicate that replaced the five flags, the run id's life,
// and the transitions noted on the cycle.
#include <gtest/gtest.h>

#include <map>
#include <utility>
#include <vector>

#include "daemon/exploration/run_state.hpp"

namespace {

using palpa::daemon::next_phase;
using palpa::daemon::RunEvent;
using palpa::daemon::RunPhase;
using palpa::daemon::RunState;

constexpr RunPhase kAllPhases[] = {
    RunPhase::kIdle,    RunPhase::kWaitingForCell, RunPhase::kBiasing, RunPhase::kCreating,
    RunPhase::kRunning, RunPhase::kEnding,         RunPhase::kStopping};
constexpr RunEvent kAllEvents[] = {RunEvent::kCellNotReady,    RunEvent::kCellReady,
                                   RunEvent::kBiasStarted,     RunEvent::kCancel,
                                   RunEvent::kExplorerStarted, RunEvent::kRunCreated,
                                   RunEvent::kCreationFailed,  RunEvent::kRunEnding,
                                   RunEvent::kEndWritten,      RunEvent::kExplorerStopped};

// The table as the design says it (run_state.hpp's diagram).
const std::map<std::pair<RunPhase, RunEvent>, RunPhase>& expected_table() {
  static const std::map<std::pair<RunPhase, RunEvent>, RunPhase> table{
      {{RunPhase::kIdle, RunEvent::kCellNotReady}, RunPhase::kWaitingForCell},
      {{RunPhase::kWaitingForCell, RunEvent::kCellReady}, RunPhase::kIdle},
      {{RunPhase::kWaitingForCell, RunEvent::kCancel}, RunPhase::kIdle},
      {{RunPhase::kIdle, RunEvent::kBiasStarted}, RunPhase::kBiasing},
      {{RunPhase::kBiasing, RunEvent::kCancel}, RunPhase::kIdle},
      {{RunPhase::kBiasing, RunEvent::kExplorerStarted}, RunPhase::kCreating},
      {{RunPhase::kCreating, RunEvent::kRunCreated}, RunPhase::kRunning},
      {{RunPhase::kCreating, RunEvent::kCreationFailed}, RunPhase::kStopping},
      {{RunPhase::kRunning, RunEvent::kRunEnding}, RunPhase::kEnding},
      {{RunPhase::kEnding, RunEvent::kEndWritten}, RunPhase::kStopping},
      {{RunPhase::kStopping, RunEvent::kExplorerStopped}, RunPhase::kIdle},
      {{RunPhase::kCreating, RunEvent::kExplorerStopped}, RunPhase::kCreating},
      {{RunPhase::kRunning, RunEvent::kExplorerStopped}, RunPhase::kRunning},
      {{RunPhase::kEnding, RunEvent::kExplorerStopped}, RunPhase::kEnding},
  };
  return table;
}

// A RunState brought to `phase` by legal transitions.
RunState reach(RunPhase phase) {
  RunState s;
  const std::map<RunPhase, std::vector<RunEvent>> paths{
      {RunPhase::kIdle, {}},
      {RunPhase::kWaitingForCell, {RunEvent::kCellNotReady}},
      {RunPhase::kBiasing, {RunEvent::kBiasStarted}},
      {RunPhase::kCreating, {RunEvent::kBiasStarted, RunEvent::kExplorerStarted}},
      {RunPhase::kRunning, {RunEvent::kBiasStarted, RunEvent::kExplorerStarted}},
      {RunPhase::kEnding, {RunEvent::kBiasStarted, RunEvent::kExplorerStarted}},
      {RunPhase::kStopping,
       {RunEvent::kBiasStarted, RunEvent::kExplorerStarted, RunEvent::kCreationFailed}},
  };
  for (RunEvent e : paths.at(phase)) {
    EXPECT_TRUE(s.apply(e));
  }
  if (phase == RunPhase::kRunning || phase == RunPhase::kEnding) {
    EXPECT_TRUE(s.run_created(7));
  }
  if (phase == RunPhase::kEnding) {
    EXPECT_TRUE(s.apply(RunEvent::kRunEnding));
  }
  EXPECT_EQ(s.phase(), phase);
  return s;
}

TEST(RunState, TheTableIsTheDesignedOne) {
  for (RunPhase from : kAllPhases) {
    for (RunEvent event : kAllEvents) {
      const auto it = expected_table().find({from, event});
      const auto to = next_phase(from, event);
      if (it == expected_table().end()) {
        EXPECT_FALSE(to) << to_string(event) << " in " << to_string(from);
      } else {
        ASSERT_TRUE(to) << to_string(event) << " in " << to_string(from);
        EXPECT_EQ(*to, it->second) << to_string(event) << " in " << to_string(from);
      }
    }
  }
}

TEST(RunState, EveryLegalTransitionIsMade) {
  for (const auto& [key, to] : expected_table()) {
    RunState s = reach(key.first);
    EXPECT_TRUE(s.apply(key.second)) << to_string(key.second) << " in " << to_string(key.first);
    EXPECT_EQ(s.phase(), to) << to_string(key.second) << " in " << to_string(key.first);
    EXPECT_EQ(s.refused(), 0u);
  }
}

TEST(RunState, EveryIllegalTransitionIsRefusedAndTheStateStays) {
  for (RunPhase from : kAllPhases) {
    for (RunEvent event : kAllEvents) {
      if (expected_table().count({from, event}) != 0) {
        continue;
      }
      RunState s = reach(from);
      const auto id = s.run_id();
      EXPECT_FALSE(s.apply(event)) << to_string(event) << " in " << to_string(from);
      EXPECT_EQ(s.phase(), from);
      EXPECT_EQ(s.run_id(), id);
      EXPECT_EQ(s.refused(), 1u);
      // On the cycle too.
      EXPECT_FALSE(s.apply_on_cycle(event));
      EXPECT_EQ(s.phase(), from);
      EXPECT_EQ(s.refused(), 2u);
      s.log_noted();
    }
  }
}

TEST(RunState, BusyFromExploreUntilTheExplorerStopped) {
  // The five flags it replaced: waiting for the gripper, biasing, being created, a run id, the
  // explorer running. Busy in every phase but kIdle.
  for (RunPhase phase : kAllPhases) {
    EXPECT_EQ(reach(phase).busy(), phase != RunPhase::kIdle) << to_string(phase);
  }
  EXPECT_FALSE(RunState().busy());
}

TEST(RunState, TheRunIdLivesFromItsCreationToItsWrittenEnd) {
  RunState s;
  EXPECT_FALSE(s.run_id());
  s.apply(RunEvent::kBiasStarted);
  s.apply(RunEvent::kExplorerStarted);
  EXPECT_FALSE(s.run_id());
  EXPECT_TRUE(s.run_created(42));
  EXPECT_EQ(s.run_id(), 42);
  s.apply(RunEvent::kRunEnding);
  EXPECT_EQ(s.run_id(), 42);
  s.apply(RunEvent::kEndWritten);
  EXPECT_FALSE(s.run_id());
  EXPECT_TRUE(s.is(RunPhase::kStopping));
  // A second id outside kCreating is refused.
  EXPECT_FALSE(s.run_created(43));
  EXPECT_FALSE(s.run_id());
}

TEST(RunState, SettleLeavesStoppingOnlyWhenTheExplorerStopped) {
  RunState s = reach(RunPhase::kStopping);
  s.settle(true);
  EXPECT_TRUE(s.is(RunPhase::kStopping));
  s.settle(false);
  EXPECT_TRUE(s.is(RunPhase::kIdle));
  // Elsewhere it does nothing.
  RunState r = reach(RunPhase::kRunning);
  r.settle(false);
  EXPECT_TRUE(r.is(RunPhase::kRunning));
  EXPECT_EQ(r.refused(), 0u);
}

TEST(RunState, TheExplorerStoppingOnTheCycleEndsStoppingAndIsLoggedLater) {
  RunState s = reach(RunPhase::kStopping);
  EXPECT_TRUE(s.apply_on_cycle(RunEvent::kExplorerStopped));
  EXPECT_TRUE(s.is(RunPhase::kIdle));
  s.log_noted();
  // While the run is still in the store, the explorer stopping changes nothing.
  for (RunPhase phase : {RunPhase::kCreating, RunPhase::kRunning, RunPhase::kEnding}) {
    RunState r = reach(phase);
    EXPECT_TRUE(r.apply_on_cycle(RunEvent::kExplorerStopped));
    EXPECT_EQ(r.phase(), phase);
    EXPECT_EQ(r.refused(), 0u);
  }
}

TEST(RunState, ManyTransitionsNotedOnTheCycleDoNotOverflow) {
  RunState s;
  for (int i = 0; i < 100; ++i) {
    EXPECT_FALSE(s.apply_on_cycle(RunEvent::kRunEnding));
  }
  EXPECT_EQ(s.refused(), 100u);
  s.log_noted();
  EXPECT_TRUE(s.is(RunPhase::kIdle));
}

TEST(RunState, EveryPhaseAndEventHasAName) {
  for (RunPhase p : kAllPhases) {
    EXPECT_STRNE(to_string(p), "?");
  }
  for (RunEvent e : kAllEvents) {
    EXPECT_STRNE(to_string(e), "?");
  }
}

}  // namespace
