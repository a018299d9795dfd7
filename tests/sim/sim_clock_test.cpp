// The WSG 50 emulator's clocks (tools/sim/wsg50/sim_clock.hpp): a stepped clock fires its timers in
// the order of their moments, each at its own moment, however coarsely it is advanced.
#include "tools/sim/wsg50/sim_clock.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace palpa::sim {
namespace {

struct Fired {
  std::string name;
  double at;
};

TEST(SteppedClock, FiresInTheOrderOfTheMomentsEachAtItsOwn) {
  SteppedClock clock;
  std::vector<Fired> fired;
  auto a = clock.make_timer();
  auto b = clock.make_timer();
  auto c = clock.make_timer();
  a->start(0.030, [&] { fired.push_back({"a", clock.now()}); });
  b->start(0.010, [&] { fired.push_back({"b", clock.now()}); });
  c->start(0.010, [&] { fired.push_back({"c", clock.now()}); });  // same moment: after b
  clock.advance_to(0.005);
  EXPECT_TRUE(fired.empty());
  EXPECT_DOUBLE_EQ(clock.now(), 0.005);
  clock.advance_to(1.0);  // one coarse step
  ASSERT_EQ(fired.size(), 3U);
  EXPECT_EQ(fired[0].name, "b");
  EXPECT_DOUBLE_EQ(fired[0].at, 0.010);
  EXPECT_EQ(fired[1].name, "c");
  EXPECT_EQ(fired[2].name, "a");
  EXPECT_DOUBLE_EQ(fired[2].at, 0.030);
  EXPECT_DOUBLE_EQ(clock.now(), 1.0);
  EXPECT_EQ(clock.pending(), 0U);
}

// A periodic timer (the emulator's auto-update re-arms itself from its callback) fires the same
// moments whether the clock moves in one step or in many.
TEST(SteppedClock, APeriodicTimerIsTheSameCoarseOrFine) {
  auto run = [](double step) {
    SteppedClock clock;
    std::vector<double> moments;
    auto timer = clock.make_timer();
    double next = 0.0;
    std::function<void()> tick = [&] {
      moments.push_back(clock.now());
      next += 0.010;
      timer->start(next, tick);
    };
    next = 0.010;
    timer->start(next, tick);
    const auto steps = static_cast<int>(std::lround(0.1 / step));
    for (int k = 1; k <= steps; ++k) {
      clock.advance_to(k * step);
    }
    clock.advance_to(0.1);
    return moments;
  };
  const auto coarse = run(0.1);
  const auto fine = run(0.001);
  ASSERT_EQ(coarse.size(), 10U);
  EXPECT_EQ(coarse, fine);
}

TEST(SteppedClock, CancelledRestartedAndDestroyedTimersDoNotFire) {
  SteppedClock clock;
  int fired = 0;
  auto cancelled = clock.make_timer();
  cancelled->start(0.01, [&] { fired += 100; });
  cancelled->cancel();
  auto restarted = clock.make_timer();
  restarted->start(0.01, [&] { fired += 10; });
  restarted->start(0.02, [&] { fired += 1; });  // replaces the first
  {
    auto destroyed = clock.make_timer();
    destroyed->start(0.01, [&] { fired += 1000; });
  }
  EXPECT_EQ(clock.pending(), 1U);
  clock.advance_to(0.05);
  EXPECT_EQ(fired, 1);
}

TEST(SteppedClock, AnEarlierTargetDoesNotTurnTimeBack) {
  SteppedClock clock;
  clock.advance_to(0.5);
  clock.advance_to(0.2);
  EXPECT_DOUBLE_EQ(clock.now(), 0.5);
}

TEST(SteppedClock, ATimerOutlivingItsClockIsHarmless) {
  std::unique_ptr<SimTimer> timer;
  {
    SteppedClock clock;
    timer = clock.make_timer();
    timer->start(0.1, [] {});
  }
  timer->start(0.2, [] {});
  timer->cancel();
  SUCCEED();
}

}  // namespace
}  // namespace palpa::sim
