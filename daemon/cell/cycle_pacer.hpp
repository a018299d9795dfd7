// The FRI session's hook in the cell: every k-th FRI cycle asks both fingertips for a frame before
// the cycle's answer goes out (LockstepSession::request_on_cycle), then hands the cycle to the
// exploration's hook. So the fingertips are read on the FRI stream's clock, as the rest of a run
// (issue 18): a sample is the one asked for on a known cycle, aligned with the robot state it is
// estimated with, and a simulated cell in lockstep answers it at that cycle's world time. k comes
// from the configured rates: the fingertip request period over the FRI send period, at least 1.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "drivers/fri/client_session.hpp"
#include "drivers/tactile/lockstep_session.hpp"

namespace palpa::daemon {

class CyclePacer final : public fri::ExplorerHook {
 public:
  CyclePacer(fri::ExplorerHook& inner, std::uint32_t every) noexcept;
  // k for a fingertip request rate (per second) and an FRI send period (ms).
  static std::uint32_t cycles_per_request(double finger_rate,
                                          std::uint32_t send_period_ms) noexcept;

  // A fingertip on a lock-step link (not a wsg_script finger, whose frames come with the
  // gripper's).
  void attach(std::size_t index, std::shared_ptr<tactile::LockstepSession> session) noexcept;
  std::optional<fri::JointArray> on_cycle(const fri::RobotState& state) noexcept override;

 private:
  fri::ExplorerHook& inner_;
  std::uint32_t every_;
  std::array<std::uint32_t, 2> countdown_{};  // cycles until a finger's next request is due
  std::array<std::shared_ptr<tactile::LockstepSession>, 2> sessions_{};
};

}  // namespace palpa::daemon
