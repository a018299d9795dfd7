// The FRI session's hook in the cell: every k-th FRI cycle asks both fingertips for a frame before
// the cycle's answer goes out (LockstepSession::request_on_cycle), then hands the cycle to the
// exploration's hook. So the fingertips are read on the FRI stream's clock, as the rest of a run
// (issue 18): a sample is the one asked for on a known cycle, aligned with the robot state it is
// estimated with, and a simulated cell in lockstep answers it at that cycle's world time. k comes
// from the configured rates: the fingertip request period over the FRI send period, at least 1.
//
// Fingertips read through the gripper's script (wsg_script, protocols.md §1.8/§1.9) are paced the
// same way, at the script's rate: every k-th cycle the gripper session sends its next 0xB0
// (wsg50::Session::poll_script_on_cycle), right after the cycle's answer — a gripper request
// allocates, so it goes from a handler posted on the cycle (preallocated, as the cycle bridge's
// wake handler), like the gripper commands. One 0xB0 is outstanding at a time: a cycle that finds
// the last unanswered asks again on the next.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "drivers/fri/client_session.hpp"
#include "drivers/fri/handler_memory.hpp"
#include "drivers/tactile/lockstep_session.hpp"
#include "drivers/wsg50/session.hpp"
#include "palpa/asio.hpp"

namespace palpa::daemon {

class CyclePacer final : public fri::ExplorerHook {
 public:
  CyclePacer(asio::io_context& io, fri::ExplorerHook& inner, std::uint32_t every) noexcept;
  // k for a fingertip request rate (per second) and an FRI send period (ms).
  static std::uint32_t cycles_per_request(double finger_rate,
                                          std::uint32_t send_period_ms) noexcept;

  // A fingertip on a lock-step link (not a wsg_script finger, whose frames come with the
  // gripper's).
  void attach(std::size_t index, std::shared_ptr<tactile::LockstepSession> session) noexcept;
  // The gripper whose script carries the wsg_script fingers' frames: its 0xB0 every `every`-th
  // cycle. The session must outlive the pacer's posted handler (the cell's io_context runs it).
  void attach_script(wsg50::Session& gripper, std::uint32_t every) noexcept;
  std::optional<fri::JointArray> on_cycle(const fri::RobotState& state) noexcept override;

 private:
  struct ScriptPoll {
    CyclePacer* self;
    using allocator_type = fri::HandlerAllocator<ScriptPoll>;
    allocator_type get_allocator() const noexcept { return allocator_type(self->script_memory_); }
    void operator()() const;
  };

  asio::io_context& io_;
  fri::ExplorerHook& inner_;
  std::uint32_t every_;
  std::array<std::uint32_t, 2> countdown_{};  // cycles until a finger's next request is due
  std::array<std::shared_ptr<tactile::LockstepSession>, 2> sessions_{};
  wsg50::Session* script_ = nullptr;
  std::uint32_t script_every_ = 1;
  std::uint32_t script_countdown_ = 0;  // cycles until the script's next 0xB0 is due
  bool script_posted_ = false;          // the ScriptPoll handler has not run yet
  fri::HandlerMemory script_memory_;
};

}  // namespace palpa::daemon
