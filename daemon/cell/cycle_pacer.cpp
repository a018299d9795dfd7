// The cell's FRI hook that paces the fingertips (cycle_pacer.hpp).
#include "daemon/cell/cycle_pacer.hpp"

#include <algorithm>
#include <cmath>

namespace palpa::daemon {

CyclePacer::CyclePacer(asio::io_context& io, fri::ExplorerHook& inner, std::uint32_t every) noexcept
    : io_(io), inner_(inner), every_(std::max<std::uint32_t>(every, 1)) {}

std::uint32_t CyclePacer::cycles_per_request(double finger_rate,
                                             std::uint32_t send_period_ms) noexcept {
  if (!(finger_rate > 0.0) || send_period_ms == 0) {
    return 1;
  }
  const double cycles = 1000.0 / finger_rate / static_cast<double>(send_period_ms);
  return static_cast<std::uint32_t>(std::max(1.0, std::round(cycles)));
}

void CyclePacer::attach(std::size_t index,
                        std::shared_ptr<tactile::LockstepSession> session) noexcept {
  if (index < sessions_.size()) {
    sessions_[index] = std::move(session);
  }
}

void CyclePacer::attach_script(wsg50::Session& gripper, std::uint32_t every) noexcept {
  script_ = &gripper;
  script_every_ = std::max<std::uint32_t>(every, 1);
}

void CyclePacer::ScriptPoll::operator()() const {
  self->script_posted_ = false;
  // Not taken (the last 0xB0 unanswered, the gripper reconnecting): asked again on the next cycle.
  self->script_countdown_ = self->script_->poll_script_on_cycle() ? self->script_every_ : 0;
}

// The post's memory is the pacer's own block (one post outstanding): only its fallback allocates.
// NOLINTNEXTLINE(bugprone-exception-escape)
std::optional<fri::JointArray> CyclePacer::on_cycle(const fri::RobotState& state) noexcept {
  for (std::size_t i = 0; i < sessions_.size(); ++i) {
    if (!sessions_[i]) {
      continue;
    }
    if (countdown_[i] > 0) {
      --countdown_[i];
    }
    // Not taken (its frame still on its way, the link reopening): asked again on the next cycle.
    if (countdown_[i] == 0 && sessions_[i]->request_on_cycle()) {
      countdown_[i] = every_;
    }
  }
  if (script_ != nullptr && !script_posted_) {
    if (script_countdown_ > 0) {
      --script_countdown_;
    }
    if (script_countdown_ == 0) {
      script_posted_ = true;
      asio::post(io_, ScriptPoll{this});
    }
  }
  return inner_.on_cycle(state);
}

}  // namespace palpa::daemon
