// Client against the emulator for 60 s at a 1 ms send period (the long run; label "long"):
// every monitoring message answered, the reflected counters right, COMMANDING_ACTIVE reached and a
// commanded joint trajectory followed.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <thread>

#include "drivers/fri/client_session.hpp"
#include "test_support.hpp"
#include "tools/sim/fri/controller_emulator.hpp"

namespace palpa::fri {
namespace {

using sim::fri::ControllerEmulator;
using sim::fri::EmulatorConfig;
using sim::fri::EmulatorStats;

// q(t) = q0 + A (1 − cos ωt) per joint: starts at rest, peak speed A·ω = 0.31 rad/s (guard: 0.5).
class TrajectoryHook : public ExplorerHook {
 public:
  std::optional<JointArray> on_cycle(const RobotState& s) noexcept override {
    if (s.session_state != SessionState::kCommandingActive || !s.message.ipo_joint_position ||
        s.guard_stop != GuardStop::kNone) {
      start_.reset();
      return std::nullopt;
    }
    const JointArray& measured = *s.message.measured_joint_position;
    if (!start_) {
      start_ = *s.message.ipo_joint_position;
      cycle_ = 0;
    } else {
      // The emulator applies a command when it arrives and reports it in its next message: the
      // measured position is one of the last few commands (more than one when an answer was late).
      double best = 1e9;
      for (std::size_t lag = 1; lag <= 3 && lag <= cycle_; ++lag) {
        const JointArray& c = sent_[(cycle_ - lag) % sent_.size()];
        double worst = 0.0;
        for (std::size_t i = 0; i < kJointCount; ++i) worst = std::max(worst, std::fabs(measured[i] - c[i]));
        best = std::min(best, worst);
      }
      if (cycle_ >= 3) max_tracking_error = std::max(max_tracking_error.load(), best);
    }
    JointArray q = *start_;
    const double t = static_cast<double>(cycle_) * s.sample_time;
    for (std::size_t i = 0; i < kJointCount; ++i) {
      q[i] += kAmplitude * (1.0 - std::cos(kOmega * t + 0.3 * static_cast<double>(i)) ) -
              kAmplitude * (1.0 - std::cos(0.3 * static_cast<double>(i)));
    }
    sent_[cycle_ % sent_.size()] = q;
    ++cycle_;
    ++commanded;
    max_excursion = std::max(max_excursion.load(), std::fabs(q[0] - (*start_)[0]));
    return q;
  }

  static constexpr double kAmplitude = 0.2;
  static constexpr double kOmega = 2 * std::numbers::pi * 0.25;
  std::atomic<double> max_tracking_error{0.0};
  std::atomic<double> max_excursion{0.0};
  std::atomic<std::uint64_t> commanded{0};

 private:
  std::optional<JointArray> start_;
  std::array<JointArray, 8> sent_{};
  std::size_t cycle_ = 0;
};

TEST(FriEmulatorLong, SixtySecondsAt1ms) {
  test::IoThread client_io;
  test::IoThread emulator_io;
  TrajectoryHook hook;
  ClientConfig c;
  c.local = {asio::ip::make_address_v4("127.0.0.1"), 0};
  ClientSession client(client_io.io, c, hook);
  client.start();
  EmulatorConfig e;
  e.send_period_ms = 1;
  e.client = client.local_endpoint();
  e.initial_joint_position = JointArray{0.0, 0.5, 0.0, -1.0, 0.0, 0.8, 0.0};
  ControllerEmulator emulator(emulator_io.io, e);
  emulator.start();
  client_io.start();
  emulator_io.start();

  // The robot application keeps asking for motion; should bad quality close the session (a loaded
  // machine), it opens a new one, as an application would.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < end) {
    emulator_io.call([&] {
      if (emulator.state() == SessionState::kIdle) emulator.open_session();
      emulator.request_motion();
      return 0;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  // The last answers arrive; then the emulator stops (its io_context then runs out of work, so
  // the statistics are taken in the same call).
  emulator_io.call([&] { emulator.end_motion(); return 0; });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const EmulatorStats es = emulator_io.call([&] {
    emulator.stop();
    return emulator.stats();
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the client drains what was sent
  const CycleStats cs = client_io.call([&] { client.stop(); return client.stats(); });
  emulator_io.join();
  client_io.join();

  std::printf("emulator: sent %llu answers %llu prompt %llu slow %llu late %llu missed %llu aborted %llu overruns %llu "
              "round trip p50 %.1f us p99.9 %.1f us max %.1f us\n",
              static_cast<unsigned long long>(es.sent), static_cast<unsigned long long>(es.answers),
              static_cast<unsigned long long>(es.prompt), static_cast<unsigned long long>(es.slow),
              static_cast<unsigned long long>(es.late), static_cast<unsigned long long>(es.missed),
              static_cast<unsigned long long>(es.sessions_aborted), static_cast<unsigned long long>(es.overruns),
              1e-3 * static_cast<double>(es.round_trip.quantile_ns(0.5)),
              1e-3 * static_cast<double>(es.round_trip.quantile_ns(0.999)), 1e-3 * static_cast<double>(es.round_trip.max_ns()));
  std::printf("client: cycles %llu replies %llu commands %llu late handler %llu late arrival %llu tracking error %.3g rad\n",
              static_cast<unsigned long long>(cs.cycles), static_cast<unsigned long long>(cs.replies),
              static_cast<unsigned long long>(cs.commands_sent), static_cast<unsigned long long>(cs.late_handler),
              static_cast<unsigned long long>(cs.late_arrival), hook.max_tracking_error.load());

  EXPECT_GT(es.sent, 50'000U);  // ≈ 60 000; fewer only if the emulator thread was starved
  // Every monitoring message answered (IDLE ones are not to be answered, §3.7).
  // (The last message or answer may still be in flight when the statistics are taken.)
  EXPECT_LE(cs.cycles, es.sent);
  EXPECT_GE(cs.cycles + 1, es.sent);
  EXPECT_EQ(cs.replies, cs.cycles - cs.idle_cycles);
  EXPECT_LE(es.answers, cs.replies);
  EXPECT_GE(es.answers + 1, cs.replies);
  EXPECT_EQ(es.reflected_errors, 0U);
  EXPECT_EQ(es.client_sequence_gaps, 0U);
  EXPECT_EQ(es.undecodable, 0U);
  EXPECT_EQ(cs.sequence_gaps, 0U);
  // Commanding reached and the trajectory followed.
  EXPECT_GE(cs.commanding_sessions, 1U);
  EXPECT_GT(hook.commanded.load(), 30'000U);
  EXPECT_GT(es.commands_applied, 30'000U);
  EXPECT_GT(hook.max_excursion.load(), 0.3);  // the trajectory really moved (2A = 0.4 rad)
  EXPECT_LT(hook.max_tracking_error.load(), 1e-9);
  EXPECT_EQ(cs.guard_stop, GuardStop::kNone);
}

}  // namespace
}  // namespace palpa::fri
