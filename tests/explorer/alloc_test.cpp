// cycle() does not allocate: the global operator new/delete are replaced with counting ones and
// every call of Explorer::cycle() of a whole exploration — all phases, their events, the estimate
// notifications — and of an aborted one is counted. (The harness's port and sink do not allocate.)

#include <gtest/gtest.h>

#include "tests/common/counting_new.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

#include "sim_harness.hpp"

namespace palpa::daemon::explorer::test {
namespace {

// A harness whose cycle() counts the allocations made inside Explorer::cycle() only.
struct CountingHarness : Harness {
  using Harness::Harness;
  std::uint64_t in_cycle = 0;
  std::uint64_t cycles_counted = 0;
  void step() {
    ++cycles;
    world.advance_to(static_cast<double>(cycles) * period);
    port.report(explorer);
    CycleInput in = input();
    if (tamper) {
      tamper(in);
    }
    const std::uint64_t before = palpa::test::allocations();
    last_output = explorer.cycle(in);
    in_cycle += palpa::test::allocations() - before;
    ++cycles_counted;
    if (last_output.joint_target) {
      world.arm().command(*last_output.joint_target);
    }
  }
};

TEST(ExplorerAllocation, NoAllocationInAnyCycleOfAWholeRun) {
  auto wc = world_config_for("balea", 3);
  wc.initial_width = wc.object.width - wc.d_offset + 2e-3;
  // Every phase and every kind of step, with short holds (accuracy is the full-run test's job).
  ExplorerOptions o = options_for(wc);
  o.tare_time = 0.2;
  o.grip_settle = 0.3;
  o.pose_hold = 0.2;
  o.step_hold = 0.2;
  o.squeeze_steps = 3;
  o.slide_time = 0.5;
  o.slide_hold = 0.3;
  o.slide_settle = 0.3;
  CountingHarness h(wc, o);
  h.step();
  ASSERT_TRUE(h.explorer.start({"balea", {}}).ok());
  while (h.explorer.running() && h.cycles < 40000) {
    h.step();
  }
  ASSERT_FALSE(h.explorer.running());
  ASSERT_EQ(h.sink.status, RunStatus::kCompleted);
  EXPECT_GT(h.cycles_counted, 2000u);
  EXPECT_EQ(h.sink.ended.size(), 4u);
  EXPECT_EQ(h.in_cycle, 0u);
}

TEST(ExplorerAllocation, NoAllocationInTheCycleThatAborts) {
  auto wc = world_config_for("balea", 3);
  wc.initial_width = wc.object.width - wc.d_offset + 2e-3;
  CountingHarness h(wc, options_for(wc));
  h.step();
  ASSERT_TRUE(h.explorer.start({"balea", {Phase::kContact, Phase::kSqueeze}}).ok());
  while (h.explorer.running() && h.explorer.trace().samples.size() < 400) {
    h.step();
  }
  ASSERT_TRUE(h.explorer.running());
  // A long reason, beyond any small-string buffer.
  h.tamper = [](CycleInput& in) { in.fingers[1].ok = false; };
  h.in_cycle = 0;
  h.step();
  EXPECT_FALSE(h.explorer.running());
  EXPECT_EQ(h.sink.status, RunStatus::kAborted);
  EXPECT_EQ(h.in_cycle, 0u);
  ASSERT_TRUE(h.explorer.trace().events.back().reason);
  EXPECT_EQ(*h.explorer.trace().events.back().reason, "finger 2: no data or faulted");
}

// The samples' storage for max_run_time (megabytes) is reserved when the explorer is made, and
// start() reuses it for every run: allocating it in start(), on the thread that answers FRI, held
// that thread 3-7 ms between two cycles under palpad's mlockall.
TEST(ExplorerAllocation, TheSampleStorageIsReservedOnceNotAtEachStart) {
  auto wc = world_config_for("balea", 3);
  wc.initial_width = wc.object.width - wc.d_offset + 2e-3;
  const ExplorerOptions o = options_for(wc);
  CountingHarness h(wc, o);
  const auto capacity = static_cast<std::size_t>(o.max_run_time / o.sample_period);
  ASSERT_GE(h.explorer.trace().samples.capacity(), capacity);
  const estimation::Sample* storage = h.explorer.trace().samples.data();
  h.step();
  for (int run = 0; run < 2; ++run) {
    ASSERT_TRUE(h.explorer.start({"balea", {Phase::kContact, Phase::kSqueeze}}).ok());
    EXPECT_TRUE(h.explorer.trace().samples.empty()) << "run " << run;
    while (h.explorer.running() && h.explorer.trace().samples.size() < 200) {
      h.step();
    }
    ASSERT_EQ(h.explorer.trace().samples.size(), 200u);
    h.explorer.abort("enough");
    while (h.explorer.running()) {
      h.step();
    }
    EXPECT_EQ(h.explorer.trace().samples.data(), storage) << "run " << run;
  }
}

}  // namespace
}  // namespace palpa::daemon::explorer::test
