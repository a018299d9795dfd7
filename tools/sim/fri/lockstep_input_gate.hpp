// In lockstep, the tick at which what a client sends to the cell's other devices is served, fixed
// by the FRI exchange rather than by how the two programs happen to be scheduled (docs/sim.md
// "--lockstep", "Bit for bit").
//
// A client such as palpad answers monitoring message K and then sends what its cycle K decided (a
// gripper command, §3.1's "answer first"); palpa-sim meanwhile runs tick K+1 as soon as that answer
// is in. Whether the command is read before or after tick K+1 is up to the scheduler, so served on
// arrival it would start at world time K or K+1 from one run to the next. Served here, everything
// that arrives after the answer to message A is served in tick A+2 — before that tick's monitoring
// message, at its world time — whether it came before tick A+1 or after it: the answer to message
// A+1 cannot come before it, because the client sends it later on the same thread (and the
// kernel delivers one thread's packets in order when both programs share a CPU; docs/sim.md).
//
// What arrives before the first monitoring message (the world held by --start-with-devices, a
// client setting up) is served at once: no world time passes until the first tick.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <utility>

#include "tools/sim/fri/controller_emulator.hpp"

namespace palpa::sim::fri {

class LockstepInputGate {
 public:
  explicit LockstepInputGate(const ControllerEmulator& controller) : controller_(controller) {}

  // Called as input arrives: `serve` runs now, or from serve_due() in the tick it belongs to.
  void defer(std::function<void()> serve);
  // Called by the tick, after the world and the gripper's clock moved to its time and before its
  // monitoring message: serves what is due by this tick, in the order it arrived.
  void serve_due();
  std::size_t held() const noexcept { return held_.size(); }

 private:
  const ControllerEmulator& controller_;
  std::deque<std::pair<std::uint32_t, std::function<void()>>> held_;  // (tick, serve)
};

}  // namespace palpa::sim::fri
