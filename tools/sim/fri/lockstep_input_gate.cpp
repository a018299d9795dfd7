#include "tools/sim/fri/lockstep_input_gate.hpp"

namespace palpa::sim::fri {

void LockstepInputGate::defer(std::function<void()> serve) {
  // next_sequence(): the message the next tick sends; the tick that sent the one before it ran.
  const std::uint32_t next = controller_.next_sequence();
  if (controller_.held() || next == 0) {
    serve();
    return;
  }
  const std::optional<std::uint32_t> answered = controller_.last_answered();
  const std::uint32_t tick = answered ? *answered + 2 : 1;
  if (tick < next && held_.empty()) {
    // Its tick has run (an answer was missed and the world went on without it): no later tick can
    // make it deterministic; it is served now, in order with nothing held.
    serve();
    return;
  }
  held_.emplace_back(tick, std::move(serve));
}

void LockstepInputGate::serve_due() {
  const std::uint32_t now = controller_.next_sequence();  // this tick's message
  while (!held_.empty() && held_.front().first <= now) {
    auto serve = std::move(held_.front().second);
    held_.pop_front();
    serve();
  }
}

}  // namespace palpa::sim::fri
