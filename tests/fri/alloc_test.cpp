// The cycle path does not allocate: the global operator new/delete are replaced with counting ones
// and 10⁵ commanding cycles (receive, decode, hook, guard, FK, encode, send) run between two
// readings.

#include <gtest/gtest.h>

#include "tests/common/counting_new.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "drivers/fri/client_session.hpp"
#include "test_support.hpp"

namespace palpa::fri {
namespace {

// A small sinusoid around the interpolator position, computed without allocating.
class SineHook : public ExplorerHook {
 public:
  std::optional<JointArray> on_cycle(const RobotState& s) noexcept override {
    if (s.session_state != SessionState::kCommandingActive || !s.message.ipo_joint_position) {
      return std::nullopt;
    }
    ++cycles;
    if (s.grasp_rotation) {
      checksum += (*s.grasp_rotation)(0, 0);
    }
    JointArray q = *s.message.ipo_joint_position;
    q[0] += 1e-4 * std::sin(1e-3 * static_cast<double>(cycles));
    return q;
  }
  std::uint64_t cycles = 0;
  double checksum = 0.0;
};

TEST(FriAllocation, NoAllocationAcross100000Cycles) {
  constexpr std::uint32_t kWarmUp = 200;
  constexpr std::uint32_t kCycles = 100'000;
  test::IoThread io;
  SineHook hook;
  ClientConfig config;
  config.local = {asio::ip::make_address_v4("127.0.0.1"), 0};
  config.guard.max_joint_speed = GuardConfig::filled(1.0);
  ClientSession session(io.io, config, hook);
  session.start();
  const auto client = session.local_endpoint();
  io.start();

  // The controller side is a plain socket; its messages are encoded on the fly (the codec does not
  // allocate, so it does not disturb the count).
  asio::io_context controller_io;
  asio::ip::udp::socket controller(controller_io, {asio::ip::make_address_v4("127.0.0.1"), 0});
  MonitoringMessage message = test::monitoring_message(0, SessionState::kCommandingActive);
  std::array<std::uint8_t, kMaxDatagramSize> out{};
  std::uint64_t encode_failures = 0;
  std::array<std::uint8_t, kMaxDatagramSize> reply{};
  asio::ip::udp::endpoint from;
  std::uint64_t wrong_reflection = 0;
  // Messages go out in bursts of 32 and the answers are read after each burst: every message is
  // still one cycle of the client, with far fewer thread wake-ups than a strict ping-pong.
  constexpr std::uint32_t kBurst = 32;
  auto run = [&](std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t first = begin; first < end; first += kBurst) {
      const std::uint32_t last = std::min(first + kBurst, end);
      for (std::uint32_t i = first; i < last; ++i) {
        message.header.sequence = i;
        const auto n = encode_monitoring(message, Version::k1, JointArrayEncoding::kUnpacked, out);
        if (!n) {
          ++encode_failures;
          continue;
        }
        controller.send_to(asio::buffer(out.data(), *n), client);
      }
      for (std::uint32_t i = first; i < last; ++i) {
        const std::size_t n = controller.receive_from(asio::buffer(reply), from);
        CommandMessage c;  // the codec does not allocate either
        if (!decode_command({reply.data(), n}, Version::k1, c) ||
            c.header.reflected_sequence != i) {
          ++wrong_reflection;
        }
      }
    }
  };
  run(0, kWarmUp);
  const std::uint64_t before = palpa::test::allocations();
  run(kWarmUp, kWarmUp + kCycles);
  const std::uint64_t after = palpa::test::allocations();

  EXPECT_EQ(after - before, 0U);
  EXPECT_EQ(wrong_reflection, 0U);
  EXPECT_EQ(encode_failures, 0U);
  const CycleStats s = io.call([&] { return session.stats(); });
  EXPECT_EQ(s.replies, kWarmUp + kCycles);
  EXPECT_EQ(s.commands_sent, kWarmUp + kCycles);
  EXPECT_EQ(s.guard_stop, GuardStop::kNone);
  EXPECT_EQ(hook.cycles, kWarmUp + kCycles);
  EXPECT_EQ(session.handler_fallback_allocations(), 0U);
  io.call([&] {
    session.stop();
    return 0;
  });
  io.join();
}

}  // namespace
}  // namespace palpa::fri
