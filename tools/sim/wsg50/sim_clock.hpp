// The WSG 50 emulator's one notion of time, and its timers: simulated seconds, and callbacks when
// simulated time reaches a moment. Two clocks: ScaledSteadyClock runs `scale` times faster than
// the steady clock (the emulator on its own, in tests); SteppedClock moves only when told to
// (advance_to), so that palpa-sim runs the gripper's motions and auto-updates on the world's time,
// the FRI controller's ticks — in lockstep as fast as palpad answers (docs/sim.md "Lockstep").
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <utility>

#include "palpa/asio.hpp"

namespace palpa::sim {

// One pending callback at a moment of simulated time; start() replaces the pending one. Destroying
// the timer cancels it.
class SimTimer {
 public:
  SimTimer() = default;
  SimTimer(const SimTimer&) = delete;
  SimTimer& operator=(const SimTimer&) = delete;
  virtual ~SimTimer() = default;
  virtual void start(double at, std::function<void()> fire) = 0;  // at: simulated seconds
  virtual void cancel() = 0;
};

class SimClock {
 public:
  SimClock() = default;
  SimClock(const SimClock&) = delete;
  SimClock& operator=(const SimClock&) = delete;
  virtual ~SimClock() = default;
  virtual double now() const = 0;  // simulated seconds since the clock's start
  virtual std::unique_ptr<SimTimer> make_timer() = 0;
};

// Simulated seconds = steady-clock seconds since construction × scale.
class ScaledSteadyClock final : public SimClock {
 public:
  using Real = std::chrono::steady_clock;
  explicit ScaledSteadyClock(asio::io_context& io, double scale = 1.0);
  double now() const override;
  std::unique_ptr<SimTimer> make_timer() override;

 private:
  asio::io_context& io_;
  double scale_;
  Real::time_point start_;
};

// Simulated time that moves only by advance_to(). The timers due by then fire in the order of their
// moments (equal moments in the order they were started), each seeing now() at its own moment, so
// that how coarsely time is advanced does not change what happens when. A timer started from a
// callback for a moment not after the target fires within the same advance.
class SteppedClock final : public SimClock {
 public:
  SteppedClock();
  double now() const override;
  std::unique_ptr<SimTimer> make_timer() override;
  // Moves to t (no earlier than now(); an earlier t only fires what is due) firing what falls due.
  void advance_to(double t);
  std::size_t pending() const;  // timers started and not yet fired or cancelled

  struct State {
    double now = 0.0;
    std::uint64_t next_order = 0;
    std::map<std::pair<double, std::uint64_t>, std::function<void()>> due;
  };

 private:
  std::shared_ptr<State> state_;
};

}  // namespace palpa::sim
