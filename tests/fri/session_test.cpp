// FRI client session against a hand-driven controller socket: the SDK's state handling (§3.7),
// counters, receiveMultiplier, reply addressing, the controller filter, guard stops and FK; device
// input ahead of a datagram handled before its cycle (ReadFirst).
#include "drivers/fri/client_session.hpp"
#include "drivers/fri/stats_json.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "robot/kinematics.hpp"
#include "test_support.hpp"

namespace palpa::fri {
namespace {

using test::FakeController;
using test::IoThread;
using test::monitoring_message;

const asio::ip::udp::endpoint kLoopbackAny{asio::ip::make_address_v4("127.0.0.1"), 0};

// Commands a fixed offset from the interpolator position; records what it saw.
class RecordingHook : public ExplorerHook {
 public:
  std::optional<JointArray> on_cycle(const RobotState& s) noexcept override {
    std::lock_guard lock(mutex);
    states.push_back(s.session_state);
    last = s;
    if (!command) {
      return std::nullopt;
    }
    return command;
  }
  std::mutex mutex;
  std::vector<SessionState> states;
  RobotState last;
  std::optional<JointArray> command;
};

// A session that commands: the controller's address is configured (without one the session only
// monitors, issue 16).
ClientConfig commanding_from(const FakeController& controller, ClientConfig config = {}) {
  config.controller_address = controller.endpoint().address();
  config.controller_port = controller.endpoint().port();
  return config;
}

class FriSession : public ::testing::Test {
 protected:
  void start(ClientConfig config = {}) {
    if (config.local.port() == 30200) {
      config.local = kLoopbackAny;
    }
    session_.emplace(io_.io, config, hook_);
    session_->start();
    client_ = session_->local_endpoint();
    io_.start();
  }
  CycleStats stats() {
    return io_.call([this] { return session_->stats(); });
  }
  void TearDown() override {
    if (session_) {
      io_.call([this] {
        session_->stop();
        return 0;
      });
    }
    io_.join();
  }

  IoThread io_;
  RecordingHook hook_;
  std::optional<ClientSession> session_;
  asio::ip::udp::endpoint client_;
};

TEST_F(FriSession, NothingIsSentInIdleAndCountersAreReflected) {
  start();
  FakeController controller;
  controller.send(monitoring_message(40, SessionState::kIdle), client_);
  controller.send(monitoring_message(41, SessionState::kMonitoringWait), client_);
  controller.send(monitoring_message(42, SessionState::kMonitoringReady), client_);
  auto first = controller.receive();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->header.message_id, kCommandMessageId);
  EXPECT_EQ(first->header.sequence, 0U);             // own counter from 0
  EXPECT_EQ(first->header.reflected_sequence, 41U);  // the IDLE message 40 was not answered
  auto second = controller.receive();
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->header.sequence, 1U);
  EXPECT_EQ(second->header.reflected_sequence, 42U);
  const CycleStats s = stats();
  EXPECT_EQ(s.cycles, 3U);
  EXPECT_EQ(s.idle_cycles, 1U);
  EXPECT_EQ(s.replies, 2U);
}

// The kernel's receive stamp (SIOCGSTAMPNS) gives every message's wait for the io thread, from the
// first one on. Each wait lies within its own send → answer span: a stale stamp (an earlier
// datagram's) or a missing one would not.
TEST_F(FriSession, EveryMessagesPickupIsMeasuredFromTheKernelStamp) {
  start();
  FakeController controller;
  std::int64_t longest_span_ns = 0;
  for (std::uint32_t i = 0; i < 3; ++i) {
    const auto sent = std::chrono::steady_clock::now();
    controller.send(monitoring_message(i, SessionState::kMonitoringReady), client_);
    ASSERT_TRUE(controller.receive().has_value());
    longest_span_ns = std::max<std::int64_t>(longest_span_ns,
                                             std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                 std::chrono::steady_clock::now() - sent)
                                                 .count());
  }
  const CycleStats s = stats();
  EXPECT_EQ(s.pickup.count(), 3U);
  EXPECT_GE(s.pickup.min_ns(), 0);
  EXPECT_LE(s.pickup.max_ns(), longest_span_ns);
}

// The controller's own gaps are counted on the kernel's receive stamps: 12 ms of silence at the
// configured 1 ms period is at least 10 missed arrivals (a stall of this machine can only add).
TEST_F(FriSession, TheControllersGapsAreCountedAsMissedArrivals) {
  start();
  FakeController controller;
  controller.send(monitoring_message(0, SessionState::kMonitoringReady), client_);
  ASSERT_TRUE(controller.receive().has_value());
  EXPECT_EQ(stats().missed_arrivals, 0U);
  std::this_thread::sleep_for(std::chrono::milliseconds(12));
  controller.send(monitoring_message(1, SessionState::kMonitoringReady), client_);
  ASSERT_TRUE(controller.receive().has_value());
  const CycleStats s = stats();
  EXPECT_GE(s.missed_arrivals, 10U);
  EXPECT_GE(s.missed_cycles, s.missed_arrivals - 1);  // the handler saw the same silence
}

// A datagram that waits for the io thread is a late pickup; it counts as busy when the thread
// was running another handler meanwhile (palpa's own work), not when that handler slept (the
// thread was not running: the machine's stall, as far as palpa can tell). The io thread runs at
// SCHED_FIFO where allowed, as palpad's does: a spinning handler preempted for half its time by
// the other tests would look held off, not busy. Where it is not allowed and that happened, the
// test cannot tell and skips.
TEST_F(FriSession, ALatePickupIsBusyOnlyWhenTheIoThreadRanMeanwhile) {
  start();
  const bool fifo = io_.call([] {
    sched_param param{};
    param.sched_priority = 1;
    return pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
  });
  struct Normal {
    test::IoThread& io;
    ~Normal() {
      io.call([] {
        sched_param param{};
        return pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
      });
    }
  } normal{io_};
  FakeController controller;
  controller.send(monitoring_message(0, SessionState::kMonitoringReady), client_);
  ASSERT_TRUE(controller.receive().has_value());
  std::atomic<bool> held_off{false};  // the spinner ran for less than half its time
  // The handler holds the io thread from before the datagram is sent until 6 ms after: whenever
  // the test thread gets to send it, the datagram waits at least that long.
  auto hold_io_thread = [&](bool spin, std::uint32_t sequence) {
    std::atomic<bool> started{false};
    std::atomic<bool> sent{false};
    asio::post(io_.io, [&started, &sent, &held_off, spin] {
      const auto cpu = [] {
        timespec t{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
        return std::chrono::seconds(t.tv_sec) + std::chrono::nanoseconds(t.tv_nsec);
      };
      const auto cpu0 = cpu();
      const auto begin = std::chrono::steady_clock::now();
      started = true;
      while (!sent) {
        if (!spin) {
          std::this_thread::sleep_for(std::chrono::microseconds(100));
        }
      }
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(6);
      if (!spin) {
        std::this_thread::sleep_until(until);
      }
      while (std::chrono::steady_clock::now() < until) {
      }
      if (spin && 2 * (cpu() - cpu0) < std::chrono::steady_clock::now() - begin) {
        held_off = true;
      }
    });
    while (!started) {
      std::this_thread::yield();
    }
    controller.send(monitoring_message(sequence, SessionState::kMonitoringReady), client_);
    sent = true;
    ASSERT_TRUE(controller.receive().has_value());
  };
  const CycleStats before = stats();
  hold_io_thread(false, 1);
  const CycleStats slept = stats();
  EXPECT_GE(slept.late_pickup, before.late_pickup + 1);
  EXPECT_EQ(slept.late_pickup_busy, before.late_pickup_busy);
  hold_io_thread(true, 2);
  const CycleStats spun = stats();
  EXPECT_GE(spun.late_pickup, slept.late_pickup + 1);
  if (held_off && !fifo) {
    GTEST_SKIP() << "the spinning handler was preempted for half its time and SCHED_FIFO is not "
                    "allowed here: busy or held off cannot be told apart";
  }
  EXPECT_EQ(spun.late_pickup_busy, slept.late_pickup_busy + 1);
}

TEST_F(FriSession, MonitoringAnswers1xWithTheCommandedPositions) {
  start();
  FakeController controller;
  controller.send(monitoring_message(1, SessionState::kMonitoringReady), client_);
  auto answer = controller.receive();
  ASSERT_TRUE(answer.has_value());
  EXPECT_EQ(answer->joint_position,
            monitoring_message(1, SessionState::kMonitoringReady).commanded_joint_position);
}

TEST_F(FriSession, MonitoringAnswers27WithTheHeaderOnly) {
  ClientConfig config;
  config.version = Version::k2_7;
  start(config);
  FakeController controller(kLoopbackAny, Version::k2_7);
  MonitoringMessage m = monitoring_message(1, SessionState::kMonitoringReady);
  m.commanded_joint_position.reset();  // not in the 2.x schema
  controller.send(m, client_);
  auto answer = controller.receive();
  ASSERT_TRUE(answer.has_value());  // decoded with the 2.7 framing and CRC
  EXPECT_EQ(answer->header.reflected_sequence, 1U);
  EXPECT_FALSE(answer->joint_position.has_value());
}

TEST_F(FriSession, CommandingWaitMirrorsTheInterpolator) {
  start();
  hook_.command = JointArray{};  // ignored outside COMMANDING_ACTIVE
  FakeController controller;
  const MonitoringMessage m = monitoring_message(7, SessionState::kCommandingWait);
  controller.send(m, client_);
  auto answer = controller.receive();
  ASSERT_TRUE(answer.has_value());
  EXPECT_EQ(answer->joint_position, m.ipo_joint_position);
}

TEST_F(FriSession, CommandingActiveSendsTheExplorersCommandOrHolds) {
  FakeController controller;
  start(commanding_from(controller));
  const MonitoringMessage wait = monitoring_message(1, SessionState::kCommandingWait);
  controller.send(wait, client_);
  ASSERT_TRUE(controller.receive().has_value());

  controller.send(monitoring_message(2, SessionState::kCommandingActive),
                  client_);  // nothing new: hold
  auto held = controller.receive();
  ASSERT_TRUE(held.has_value());
  EXPECT_EQ(held->joint_position, wait.ipo_joint_position);

  JointArray next = *wait.ipo_joint_position;
  next[2] += 0.0003;
  {
    std::lock_guard lock(hook_.mutex);
    hook_.command = next;
  }
  controller.send(monitoring_message(3, SessionState::kCommandingActive), client_);
  auto commanded = controller.receive();
  ASSERT_TRUE(commanded.has_value());
  EXPECT_EQ(commanded->joint_position, next);
  EXPECT_EQ(stats().commands_sent, 2U);
}

TEST_F(FriSession, RejectedCommandStopsTheExplorationAndHolds) {
  FakeController controller;
  start(commanding_from(controller));
  const MonitoringMessage wait = monitoring_message(1, SessionState::kCommandingWait);
  controller.send(wait, client_);
  ASSERT_TRUE(controller.receive().has_value());
  JointArray jump = *wait.ipo_joint_position;
  jump[4] += 0.01;  // 10 mrad in 1 ms: above 0.5 rad/s
  {
    std::lock_guard lock(hook_.mutex);
    hook_.command = jump;
  }
  controller.send(monitoring_message(2, SessionState::kCommandingActive), client_);
  auto answer = controller.receive();
  ASSERT_TRUE(answer.has_value());
  EXPECT_EQ(answer->joint_position,
            wait.ipo_joint_position);  // the last safe command, not a clipped one
  controller.send(monitoring_message(3, SessionState::kCommandingActive), client_);
  ASSERT_TRUE(controller.receive().has_value());
  const CycleStats s = stats();
  EXPECT_EQ(s.guard_stop, GuardStop::kStepTooLarge);
  EXPECT_EQ(s.guard_stop_joint, 4U);
  std::lock_guard lock(hook_.mutex);
  EXPECT_EQ(hook_.last.guard_stop, GuardStop::kStepTooLarge);  // the explorer is told
}

TEST_F(FriSession, EveryReceiveMultiplierthMessageIsAnswered) {
  ClientConfig config;
  config.receive_multiplier = 3;
  start(config);
  FakeController controller;
  for (std::uint32_t seq = 0; seq < 9; ++seq) {
    controller.send(monitoring_message(seq, SessionState::kMonitoringReady, 3U), client_);
  }
  for (std::uint32_t expected : {2U, 5U, 8U}) {
    auto answer = controller.receive();
    ASSERT_TRUE(answer.has_value());
    EXPECT_EQ(answer->header.reflected_sequence, expected);
  }
  EXPECT_EQ(stats().protocol_faults, 0U);
  // A message claiming another multiplier (0: every message) is a protocol fault: the answers keep
  // the configured rhythm, and the guard stops with the received and the configured value.
  for (std::uint32_t seq = 9; seq < 12; ++seq) {
    controller.send(monitoring_message(seq, SessionState::kMonitoringReady, 0U), client_);
  }
  auto answer = controller.receive();
  ASSERT_TRUE(answer.has_value());
  EXPECT_EQ(answer->header.reflected_sequence, 11U);
  EXPECT_EQ(answer->header.sequence, 3U);
  const CycleStats s = stats();
  EXPECT_EQ(s.protocol_faults, 3U);
  EXPECT_EQ(s.guard_stop, GuardStop::kProtocolFault);
  EXPECT_EQ(s.guard_stop_detail.source, GuardSource::kReceiveMultiplier);
  EXPECT_EQ(s.guard_stop_detail.value, 1.0);
  EXPECT_EQ(s.guard_stop_detail.limit, 3.0);
}

TEST_F(FriSession, RepliesGoToTheSenderOfTheLatestMonitoringMessage) {
  start();
  FakeController a;
  FakeController b;
  a.send(monitoring_message(1, SessionState::kMonitoringWait), client_);
  auto to_a = a.receive();
  ASSERT_TRUE(to_a.has_value());
  EXPECT_EQ(to_a->header.reflected_sequence, 1U);
  b.send(monitoring_message(2, SessionState::kMonitoringWait), client_);
  auto to_b = b.receive();
  ASSERT_TRUE(to_b.has_value());
  EXPECT_EQ(to_b->header.reflected_sequence, 2U);
}

TEST_F(FriSession, WithAControllerAddressOthersAreDropped) {
  // §5: the simulated controller binds a second loopback address with the client's port number.
  ClientConfig config;
  config.local = kLoopbackAny;
  config.controller_address = asio::ip::make_address("127.0.0.2");
  session_.emplace(io_.io, config, hook_);
  session_->start();
  client_ = session_->local_endpoint();
  io_.start();

  FakeController stranger;  // 127.0.0.1, another port
  FakeController wrong_port({asio::ip::make_address_v4("127.0.0.2"), 0});
  FakeController controller({asio::ip::make_address_v4("127.0.0.2"), client_.port()});
  stranger.send(monitoring_message(1, SessionState::kMonitoringWait), client_);
  wrong_port.send(monitoring_message(2, SessionState::kMonitoringWait), client_);
  controller.send(monitoring_message(3, SessionState::kMonitoringWait), client_);
  auto answer = controller.receive();
  ASSERT_TRUE(answer.has_value());
  EXPECT_EQ(answer->header.reflected_sequence, 3U);
  EXPECT_EQ(answer->header.sequence, 0U);
  const CycleStats s = stats();
  EXPECT_EQ(s.foreign_datagrams, 2U);
  EXPECT_EQ(s.cycles, 1U);
}

TEST_F(FriSession, BadDatagramsAreCountedByReasonAndNotAnswered) {
  start();
  FakeController controller;
  controller.send_bytes({0xFF, 0xFF, 0xFF}, client_);
  controller.send_bytes(std::vector<std::uint8_t>(kMaxDatagramSize + 200, 0), client_);
  MonitoringMessage wrong = monitoring_message(5, SessionState::kMonitoringWait);
  wrong.header.message_id = kCommandMessageId;
  controller.send(wrong, client_);
  controller.send(monitoring_message(6, SessionState::kMonitoringWait), client_);
  auto answer = controller.receive();
  ASSERT_TRUE(answer.has_value());
  EXPECT_EQ(answer->header.reflected_sequence, 6U);
  const CycleStats s = stats();
  EXPECT_EQ(s.decode_errors[static_cast<std::size_t>(DecodeError::kMalformed)], 1U);
  EXPECT_EQ(s.decode_errors[static_cast<std::size_t>(DecodeError::kTooLong)], 1U);
  EXPECT_EQ(s.decode_errors[static_cast<std::size_t>(DecodeError::kWrongMessageIdentifier)], 1U);
  EXPECT_EQ(s.last_decode_error, DecodeError::kWrongMessageIdentifier);
}

TEST_F(FriSession, SequenceGapsAndSessionChangesAreCounted) {
  start();
  FakeController controller;
  for (std::uint32_t seq : {10U, 11U, 14U}) {
    controller.send(monitoring_message(seq, SessionState::kCommandingActive), client_);
  }
  controller.send(monitoring_message(15, SessionState::kMonitoringWait), client_);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(controller.receive().has_value());
  }
  const CycleStats s = stats();
  EXPECT_EQ(s.sequence_gaps, 1U);
  EXPECT_EQ(s.lost_messages, 2U);
  EXPECT_EQ(s.commanding_sessions, 1U);
  EXPECT_EQ(s.commanding_ended, 1U);
  EXPECT_EQ(s.commanding_ended_to, SessionState::kMonitoringWait);
  EXPECT_EQ(s.session_state, SessionState::kMonitoringWait);
}

TEST_F(FriSession, ExplorerGetsTheGraspRotationFromMeasuredJoints) {
  ClientConfig config;
  config.rotation_flange_grasp =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  start(config);
  FakeController controller;
  const MonitoringMessage m = monitoring_message(1, SessionState::kMonitoringWait);
  controller.send(m, client_);
  ASSERT_TRUE(controller.receive().has_value());
  const estimation::JointVector q =
      Eigen::Map<const estimation::JointVector>(m.measured_joint_position->data());
  const Eigen::Matrix3d expected = estimation::grasp_rotation(q, config.rotation_flange_grasp);
  std::lock_guard lock(hook_.mutex);
  ASSERT_TRUE(hook_.last.grasp_rotation.has_value());
  EXPECT_TRUE(hook_.last.grasp_rotation->isApprox(expected, 1e-12));
  EXPECT_FALSE(hook_.last.grasp_rotation->isApprox(Eigen::Matrix3d::Identity(), 1e-3));
}

// ReadFirst (docs/fri.md "Client cycle"): a device like the WSG 50 session, whose read posts the
// completion that acts on what it read. Its datagram and a monitoring message come in one wake of
// the io thread, the device's first: the reactor hands over both reads in that order, so the
// device's completion is queued behind the monitoring message's cycle — unless the cycle waits for
// it, as it must.
class PostingDevice final : public ClientSession::ReadFirst {
 public:
  explicit PostingDevice(asio::io_context& io)
      : io_(io), socket_(io, asio::ip::udp::endpoint(asio::ip::make_address_v4("127.0.0.1"), 0)) {}
  asio::ip::udp::endpoint endpoint() const { return socket_.local_endpoint(); }
  void read() {
    socket_.async_receive(asio::buffer(buffer_), [this](const error_code& ec, std::size_t) {
      if (ec) {
        return;
      }
      ++posted_;
      asio::post(io_, [this] {
        --posted_;
        ++handled;
      });
      read();
    });
  }
  void close() {
    error_code ignored;
    socket_.close(ignored);
  }
  bool waiting() noexcept override {
    error_code ec;
    return always_waiting || posted_ > 0 || socket_.available(ec) > 0;
  }
  std::atomic<int> handled{0};
  bool always_waiting = false;

 private:
  asio::io_context& io_;
  asio::ip::udp::socket socket_;
  std::array<std::uint8_t, 64> buffer_{};
  int posted_ = 0;
};

// What the device had handled when each cycle ran.
class DeviceSeenHook final : public ExplorerHook {
 public:
  explicit DeviceSeenHook(const PostingDevice& device) : device_(device) {}
  std::optional<JointArray> on_cycle(const RobotState&) noexcept override {
    seen.push_back(device_.handled.load());
    return std::nullopt;
  }
  std::vector<int> seen;

 private:
  const PostingDevice& device_;
};

class FriReadFirst : public ::testing::Test {
 protected:
  void SetUp() override {
    ClientConfig config;
    config.local = kLoopbackAny;
    session_.emplace(io_.io, config, hook_);
    session_->set_read_first(&device_);
    session_->start();
    device_.read();
    io_.start();
  }
  void TearDown() override {
    io_.call([this] {
      session_->stop();
      device_.close();
      return 0;
    });
    io_.join();
  }
  // The device's datagram, then the monitoring message, both while the io thread is held: they
  // come to it in one wake, the device's first.
  void send_both(FakeController& controller, std::uint32_t sequence) {
    // Shared with the holding handler, which may still read `release` after this returns.
    struct Hold {
      std::atomic<bool> held{false};
      std::atomic<bool> release{false};
    };
    auto hold = std::make_shared<Hold>();
    asio::post(io_.io, [hold] {
      hold->held = true;
      while (!hold->release) {
        std::this_thread::yield();
      }
    });
    while (!hold->held) {
      std::this_thread::yield();
    }
    controller.send_bytes({1, 2, 3}, device_.endpoint());
    controller.send(monitoring_message(sequence, SessionState::kMonitoringReady),
                    session_->local_endpoint());
    hold->release = true;
  }
  CycleStats stats() {
    return io_.call([this] { return session_->stats(); });
  }

  IoThread io_;
  PostingDevice device_{io_.io};
  DeviceSeenHook hook_{device_};
  std::optional<ClientSession> session_;
};

TEST_F(FriReadFirst, ACycleRunsOnceTheDeviceInputAheadOfItsDatagramIsHandled) {
  FakeController controller;
  for (std::uint32_t k = 1; k <= 3; ++k) {
    send_both(controller, k);
    ASSERT_TRUE(controller.receive().has_value()) << k;
  }
  EXPECT_EQ(io_.call([this] { return hook_.seen; }), (std::vector<int>{1, 2, 3}));
  const CycleStats s = stats();
  EXPECT_GE(s.read_first_turns, 3U);  // at least one turn for each completion
  EXPECT_EQ(s.read_first_exhausted, 0U);
}

// A device that never stops sending holds a datagram back for kReadFirstTurns turns, not longer:
// the cycle runs and answers, and the limit is counted.
TEST_F(FriReadFirst, ADeviceThatIsNeverDoneHoldsTheCycleForTheTurnLimitOnly) {
  io_.call([this] {
    device_.always_waiting = true;
    return 0;
  });
  FakeController controller;
  controller.send(monitoring_message(1, SessionState::kMonitoringReady),
                  session_->local_endpoint());
  ASSERT_TRUE(controller.receive().has_value());
  const CycleStats s = stats();
  EXPECT_EQ(s.read_first_turns, static_cast<std::uint64_t>(ClientSession::kReadFirstTurns));
  EXPECT_EQ(s.read_first_exhausted, 1U);
  EXPECT_EQ(s.cycles, 1U);
}

TEST(FriLatenessWarnings, AtMostOnePerIntervalAndOnlyWithNews) {
  using namespace std::chrono_literals;
  LatenessWarnings warnings(10s);
  CycleStats s;
  const auto t0 = std::chrono::steady_clock::time_point{} + 100s;
  EXPECT_FALSE(warnings.poll(s, t0).has_value());
  s.late_handler = 3;
  auto w = warnings.poll(s, t0);
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(w->late_handler, 3U);
  s.late_handler = 5;
  EXPECT_FALSE(warnings.poll(s, t0 + 5s).has_value());  // rate-limited
  s.missed_cycles = 1;
  EXPECT_FALSE(warnings.poll(s, t0 + 9s).has_value());
  w = warnings.poll(s, t0 + 11s);
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(w->late_handler, 2U);
  EXPECT_EQ(w->missed_cycles, 1U);
  EXPECT_EQ(w->suppressed_polls, 2U);
  EXPECT_FALSE(warnings.poll(s, t0 + 30s).has_value());  // nothing new
}

TEST(FriHistogram, QuantilesFromBins) {
  Histogram<100> h(10);
  for (int i = 0; i < 1000; ++i) {
    h.add(i);  // 0 … 999 ns, 10 ns bins, last bin ≥ 990
  }
  EXPECT_EQ(h.count(), 1000U);
  EXPECT_EQ(h.max_ns(), 999);
  EXPECT_EQ(h.quantile_ns(0.5), 500);
  EXPECT_EQ(h.quantile_ns(0.0), 10);
  EXPECT_EQ(h.quantile_ns(1.0), 999);
  h.add(1'000'000);
  EXPECT_EQ(h.quantile_ns(1.0), 1'000'000);
}

}  // namespace
}  // namespace palpa::fri

namespace palpa::fri {
namespace {

TEST(FriStatsJson, ReportsStateCountersAndHistograms) {
  CycleStats s;
  s.session_state = SessionState::kCommandingActive;
  s.quality = Quality::kGood;
  s.cycles = 10;
  s.decode_errors[static_cast<std::size_t>(DecodeError::kCrcMismatch)] = 2;
  s.handler.add(12'000);
  s.guard_stop = GuardStop::kOutsideLimits;
  s.guard_stop_joint = 6;
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(j.at("session_state"), "COMMANDING_ACTIVE");
  EXPECT_EQ(j.at("quality"), "GOOD");
  EXPECT_EQ(j.at("cycles"), 10);
  EXPECT_EQ(j.at("decode_errors").at("2.7 CRC-32 mismatch"), 2);
  EXPECT_DOUBLE_EQ(j.at("handler").at("max_us").get<double>(), 12.0);
  EXPECT_EQ(j.at("guard_stop_joint"), 7);
  EXPECT_FALSE(j.contains("commanding_ended_to"));
}

}  // namespace
}  // namespace palpa::fri
