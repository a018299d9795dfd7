// Client against the emulator for 60 s at a 1 ms send period (the long run; label "long"):
// every monitoring message answered, the reflected counters right, COMMANDING_ACTIVE reached and a
// commanded joint trajectory followed; then the client made late on purpose: the emulator drops the
// quality and ends commanding, and the client reports it.
//
// Both threads run SCHED_FIFO where the system allows it (palpad's cycle does, config
// realtime.priority; so does the controller's real-time side): on a loaded 2-core machine a
// normal-priority thread is held up for tens of milliseconds, which is the scheduler's doing, not
// the client's. Both are pinned to one CPU, the emulator above the client (see IoThread::pin): then
// the emulator's own lateness (overruns, late sends, held-up ticks; counted apart and printed)
// covers every stall that also held the client, and is never counted as the client's miss.
//
// The process locks its memory, as palpad does (realtime.mlockall): this kind of machine reclaims
// pages proactively, and a client thread waiting on a page read while the emulator runs is a miss
// the emulator cannot tell from the client's. What remains is the machine's: on this 2-core VM a
// datagram once took 4.1 ms through the loopback (the kernel's delivery deferred, the client's
// handler 0.2 ms at most), once the client thread was held 9 ms. A handful of such late or missed
// answers in 60 000 (kStallAllowance) is accepted; what the test holds is that they stay that
// rare and that the session was never ended. The client's late handlers (over late_margin of a
// period from its kernel receive stamp to its send) are printed, not judged: a stall of the VM
// while the handler runs makes them (11 in one run with no answer late), and one that makes an
// answer late is counted by the emulator.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <thread>

#include "drivers/fri/client_session.hpp"
#include "palpa/memory_lock.hpp"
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
    if (s.session_state == SessionState::kCommandingActive && delay_us.load() > 0) {
      std::this_thread::sleep_for(std::chrono::microseconds(delay_us.load()));  // a late client
    }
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
        for (std::size_t i = 0; i < kJointCount; ++i) {
          worst = std::max(worst, std::fabs(measured[i] - c[i]));
        }
        best = std::min(best, worst);
      }
      if (cycle_ >= 3) {
        max_tracking_error = std::max(max_tracking_error.load(), best);
      }
    }
    JointArray q = *start_;
    const double t = static_cast<double>(cycle_) * s.sample_time;
    for (std::size_t i = 0; i < kJointCount; ++i) {
      q[i] += kAmplitude * (1.0 - std::cos(kOmega * t + 0.3 * static_cast<double>(i))) -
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
  std::atomic<int> delay_us{0};

 private:
  std::optional<JointArray> start_;
  std::array<JointArray, 8> sent_{};
  std::size_t cycle_ = 0;
};

// Late or missed answers in 60 000 that the machine may cause (see the top of the file).
constexpr unsigned kStallAllowance = 3;

struct ThreadFaults {
  long major = 0;
  long involuntary = 0;
};

ThreadFaults thread_faults() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return {u.ru_majflt, u.ru_nivcsw};
}

TEST(FriEmulatorLong, SixtySecondsAt1msThenALateClient) {
  const std::string locked = lock_all_memory();
  std::printf("memory: %s\n", locked.empty() ? "locked (mlockall)" : locked.c_str());
  test::IoThread client_io;
  test::IoThread emulator_io;
  TrajectoryHook hook;
  ClientConfig c;
  c.local = {asio::ip::make_address_v4("127.0.0.1"), 0};
  // The client commands only its configured controller (issue 16): the emulator on 127.0.0.2 with
  // the client's port number, as palpa-sim and the cell do (protocols.md §5).
  c.controller_address = asio::ip::make_address("127.0.0.2");
  ClientSession client(client_io.io, c, hook);
  client.start();
  EmulatorConfig e;
  e.send_period_ms = 1;
  e.bind = {asio::ip::make_address_v4("127.0.0.2"), client.local_endpoint().port()};
  e.client = client.local_endpoint();
  e.initial_joint_position = JointArray{0.0, 0.5, 0.0, -1.0, 0.0, 0.8, 0.0};
  ControllerEmulator emulator(emulator_io.io, e);
  // The emulator's first message goes out once both threads have their policy and CPU: the first
  // answer was 3.2 ms late when the client thread was moved to its CPU while answering it.
  asio::steady_timer emulator_waits(emulator_io.io,
                                    std::chrono::hours(1));  // keeps its io_context running
  emulator_waits.async_wait([](const error_code&) {});
  client_io.start();
  emulator_io.start();
  const bool realtime = client_io.make_realtime(80) && emulator_io.make_realtime(81);
  const int cpu = test::last_allowed_cpu();
  const bool pinned = client_io.pin(cpu) && emulator_io.pin(cpu);
  emulator_io.call([&] {
    emulator.start();
    emulator_waits.cancel();
    return 0;
  });
  std::printf(
      "threads: %s, %s\n",
      realtime ? "SCHED_FIFO (client 80, emulator 81)"
               : "normal policy (SCHED_FIFO refused): the run depends on the machine's load",
      pinned ? ("both on CPU " + std::to_string(cpu)).c_str() : "not pinned (affinity refused)");

  const ThreadFaults client_before = client_io.call([] { return thread_faults(); });
  const ThreadFaults emulator_before = emulator_io.call([] { return thread_faults(); });

  // The robot application keeps asking for motion; should bad quality close the session (then the
  // test fails below), it opens a new one, as an application would, so the figures go on.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < end) {
    emulator_io.call([&] {
      if (emulator.state() == SessionState::kIdle) {
        emulator.open_session();
      }
      emulator.request_motion();
      return 0;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  // The 60 s verdict: the emulator's counters and the tracking, taken before the client is made
  // late.
  const EmulatorStats es = emulator_io.call([&] { return emulator.stats(); });
  const double tracking_error = hook.max_tracking_error.load();
  const CycleStats cs = client_io.call([&] { return client.stats(); });
  const ThreadFaults client_after = client_io.call([] { return thread_faults(); });
  const ThreadFaults emulator_after = emulator_io.call([] { return thread_faults(); });
  std::printf(
      "threads in the 60 s: client major faults %ld involuntary switches %ld; emulator major "
      "faults %ld "
      "involuntary switches %ld\n",
      client_after.major - client_before.major,
      client_after.involuntary - client_before.involuntary,
      emulator_after.major - emulator_before.major,
      emulator_after.involuntary - emulator_before.involuntary);

  std::printf(
      "emulator: sent %llu answers %llu prompt %llu slow %llu late %llu missed %llu answered after "
      "missed %llu "
      "aborted %llu; its own lateness: overruns %llu late sends %llu held-up sends %llu deferred "
      "checks %llu "
      "held-up ticks %llu stalled answers %llu; "
      "round trip p50 %.1f us p99.9 %.1f us max %.1f us\n",
      static_cast<unsigned long long>(es.sent), static_cast<unsigned long long>(es.answers),
      static_cast<unsigned long long>(es.prompt), static_cast<unsigned long long>(es.slow),
      static_cast<unsigned long long>(es.late), static_cast<unsigned long long>(es.missed),
      static_cast<unsigned long long>(es.answered_after_missed),
      static_cast<unsigned long long>(es.sessions_aborted),
      static_cast<unsigned long long>(es.overruns), static_cast<unsigned long long>(es.late_sends),
      static_cast<unsigned long long>(es.held_up_sends),
      static_cast<unsigned long long>(es.deferred_checks),
      static_cast<unsigned long long>(es.held_up_ticks),
      static_cast<unsigned long long>(es.stalled_answers),
      1e-3 * static_cast<double>(es.round_trip.quantile_ns(0.5)),
      1e-3 * static_cast<double>(es.round_trip.quantile_ns(0.999)),
      1e-3 * static_cast<double>(es.round_trip.max_ns()));
  std::printf(
      "client: cycles %llu replies %llu commands %llu late handler %llu late arrival %llu "
      "handler p99.9 %.1f us max %.1f us tracking error %.3g rad\n",
      static_cast<unsigned long long>(cs.cycles), static_cast<unsigned long long>(cs.replies),
      static_cast<unsigned long long>(cs.commands_sent),
      static_cast<unsigned long long>(cs.late_handler),
      static_cast<unsigned long long>(cs.late_arrival),
      1e-3 * static_cast<double>(cs.handler.quantile_ns(0.999)),
      1e-3 * static_cast<double>(cs.handler.max_ns()), tracking_error);

  EXPECT_GT(es.sent, 50'000U);  // ≈ 60 000; fewer only if the emulator thread was starved
  // Every monitoring message answered in time: no answer the emulator missed or got late, so the
  // session was never ended; a handful the machine caused (above).
  EXPECT_LE(es.missed + es.late, kStallAllowance)
      << "more late or missed answers than the machine explains";
  EXPECT_LE(es.answered_after_missed, 2 * es.missed);  // the answers that came after their miss
  EXPECT_EQ(es.sessions_aborted, 0U);
  EXPECT_EQ(es.reflected_errors, 0U);
  EXPECT_EQ(es.client_sequence_gaps, 0U);
  EXPECT_EQ(es.undecodable, 0U);
  // Commanding reached once and the trajectory followed.
  EXPECT_EQ(cs.commanding_sessions, 1U);
  EXPECT_EQ(cs.commanding_ended, 0U);
  EXPECT_GT(hook.commanded.load(), 50'000U);
  EXPECT_GT(es.commands_applied, 50'000U);
  EXPECT_GT(hook.max_excursion.load(), 0.3);  // the trajectory really moved (2A = 0.4 rad)
  EXPECT_LT(tracking_error, 1e-9);
  EXPECT_EQ(cs.guard_stop, GuardStop::kNone);

  // The client made late on purpose: 3 ms in every COMMANDING_ACTIVE cycle.
  hook.delay_us = 3000;
  const bool aborted = test::eventually(
      [&] { return emulator_io.call([&] { return emulator.stats().sessions_aborted; }) > 0; });
  hook.delay_us = 0;
  ASSERT_TRUE(aborted) << "the emulator did not end commanding for a client 3 ms late";
  EXPECT_EQ(emulator_io.call([&] { return emulator.state(); }), SessionState::kIdle);
  ASSERT_TRUE(test::eventually([&] {
    return client_io.call([&] { return client.stats().session_state; }) == SessionState::kIdle;
  }));
  const CycleStats late = client_io.call([&] { return client.stats(); });  // the client reports it
  EXPECT_EQ(late.commanding_ended, 1U);
  EXPECT_EQ(late.commanding_ended_to, SessionState::kIdle);
  EXPECT_EQ(late.commanding_ended_quality, Quality::kPoor);
  EXPECT_GE(late.quality_drops, 1U);
  EXPECT_GT(late.late_handler, cs.late_handler);

  // The last answers arrive; then the emulator stops (its io_context then runs out of work, so
  // the statistics are taken in the same call).
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const EmulatorStats fs = emulator_io.call([&] {
    emulator.stop();
    return emulator.stats();
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the client drains what was sent
  const CycleStats fc = client_io.call([&] {
    client.stop();
    return client.stats();
  });
  emulator_io.join();
  client_io.join();
  std::printf(
      "after the late phase: emulator late %llu missed %llu aborted %llu; client late handler "
      "%llu, "
      "commanding ended to %s at quality %s\n",
      static_cast<unsigned long long>(fs.late - es.late),
      static_cast<unsigned long long>(fs.missed - es.missed),
      static_cast<unsigned long long>(fs.sessions_aborted),
      static_cast<unsigned long long>(fc.late_handler),
      late.commanding_ended_to == SessionState::kIdle ? "IDLE" : "another state",
      late.commanding_ended_quality == Quality::kPoor ? "POOR" : "another");
  // Over the whole run every non-IDLE message was answered once (IDLE ones are not to be answered,
  // §3.7), with the right reflected counters; the last message may still be in flight.
  EXPECT_LE(fc.cycles, fs.sent);
  EXPECT_GE(fc.cycles + 1, fs.sent);
  EXPECT_EQ(fc.replies, fc.cycles - fc.idle_cycles);
  EXPECT_LE(fs.answers, fc.replies);
  EXPECT_GE(fs.answers + 1, fc.replies);
  EXPECT_EQ(fs.reflected_errors, 0U);
  EXPECT_EQ(fs.client_sequence_gaps, 0U);
  EXPECT_EQ(fc.sequence_gaps, 0U);
  EXPECT_EQ(fc.guard_stop, GuardStop::kNone);
}

}  // namespace
}  // namespace palpa::fri
