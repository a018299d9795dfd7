// The cell's FRI hook that paces the fingertips (daemon/cell/cycle_pacer.hpp): every k-th cycle
// asks each attached fingertip for a frame, a cycle that cannot (the frame still on its way) asks
// again on the next one, and every cycle goes on to the exploration's hook unchanged; the gripper's
// script (wsg_script fingertips) likewise, its 0xB0 sent after the cycle.
#include "daemon/cell/cycle_pacer.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "drivers/tactile/lockstep_session.hpp"
#include "drivers/wsg50/session.hpp"
#include "tests/common/run_until.hpp"
#include "tests/tactile/sim_fixture.hpp"
#include "tools/sim/tactile/finger_emulator.hpp"
#include "tools/sim/wsg50/emulator.hpp"

namespace {

using namespace tactile_test;
using namespace std::chrono_literals;
using palpa::daemon::CyclePacer;
namespace fri = palpa::fri;

// The exploration's hook: counts its cycles and answers a command built from the state it saw.
class EchoHook final : public fri::ExplorerHook {
 public:
  std::optional<fri::JointArray> on_cycle(const fri::RobotState& state) noexcept override {
    ++cycles;
    fri::JointArray command{};
    command[0] = state.sample_time;
    return command;
  }
  int cycles = 0;
};

TEST(CyclePacer, CyclesPerRequestIsTheFingerPeriodOverTheSendPeriod) {
  EXPECT_EQ(CyclePacer::cycles_per_request(500.0, 1), 2U);
  EXPECT_EQ(CyclePacer::cycles_per_request(250.0, 1), 4U);
  EXPECT_EQ(CyclePacer::cycles_per_request(300.0, 1), 3U);  // 3.33 cycles: the nearest
  EXPECT_EQ(CyclePacer::cycles_per_request(100.0, 5), 2U);
  // Fingers asked at least as often as the cycles come: every cycle.
  EXPECT_EQ(CyclePacer::cycles_per_request(500.0, 2), 1U);
  EXPECT_EQ(CyclePacer::cycles_per_request(500.0, 10), 1U);
  // Rates that do not make a period (as fast as the finger answers, nonsense): every cycle.
  EXPECT_EQ(CyclePacer::cycles_per_request(0.0, 1), 1U);
  EXPECT_EQ(CyclePacer::cycles_per_request(-5.0, 1), 1U);
  EXPECT_EQ(CyclePacer::cycles_per_request(std::numeric_limits<double>::quiet_NaN(), 1), 1U);
  EXPECT_EQ(CyclePacer::cycles_per_request(500.0, 0), 1U);
}

TEST(CyclePacer, WithoutFingersEveryCycleGoesToTheExploration) {
  palpa::asio::io_context io;
  EchoHook hook;
  CyclePacer pacer(io, hook, 0);  // k = 0 is taken as 1
  fri::RobotState state;
  state.sample_time = 0.004;
  for (int c = 0; c < 5; ++c) {
    const auto command = pacer.on_cycle(state);
    ASSERT_TRUE(command.has_value());
    EXPECT_EQ((*command)[0], 0.004);
  }
  EXPECT_EQ(hook.cycles, 5);
}

// A fingertip (the emulator on a pty) on a grid too slow to matter (one request per 100 s): what it
// is asked, it is asked by the pacer. Each cycle's frame is read in before the next cycle, except
// where the test holds it back.
class PacedFinger : public ::testing::Test {
 protected:
  void SetUp() override {
    auto model =
        st::FingerModel::from_file(finger_file("sim1/K_sim1.txt"), st::SensorEffects::none(), 7);
    ASSERT_TRUE(model.ok());
    st::EmulatorOptions eo;
    eo.tcp = false;
    auto emulator = st::FingerEmulator::create(
        io_, std::move(model).value(), std::make_shared<st::FunctionWrenchSource>([](double) {
          return tt::Wrench::Zero().eval();
        }),
        std::make_shared<st::RealTimeClock>(), eo);
    ASSERT_TRUE(emulator.ok());
    emulator_ = std::move(emulator).value();
    auto lin = tt::load_calibration(finger_file("sim1/K_sim1.txt"));
    ASSERT_TRUE(lin.ok());
    tt::FingerOptions fo;
    fo.name = "finger1";
    finger_ = tt::TactileFinger::create(io_, std::move(lin).value(), fo);
    tt::LockstepOptions lo;
    lo.rate = 0.01;
    lo.cycle_fallback = 100s;
    lo.frame_deadline = 2s;  // a pty exchange can take 100s of ms on a loaded machine
    lo.handshake_deadline = 2s;
    session_ = tt::LockstepSession::create(
        io_, finger_,
        std::make_unique<tt::SerialFingerLink>(
            io_, palpa::transport::SerialLineOptions{emulator_->pty_path(), 1'000'000, 1, true}),
        lo);
    session_->start();
    ASSERT_TRUE(run_until(
        io_, [&] { return finger_->stats().handshakes >= 1; }, 10s))
        << session_->last_error();
  }
  void TearDown() override {
    if (session_) {
      session_->stop();
    }
    io_.poll();
  }
  std::uint64_t requests() const { return finger_->stats().requests; }
  void read_frame(std::uint64_t frames_before) {
    ASSERT_TRUE(run_until(
        io_, [&] { return finger_->stats().frames > frames_before; }, 10s))
        << session_->last_error();
  }

  palpa::asio::io_context io_;
  std::shared_ptr<st::FingerEmulator> emulator_;
  std::shared_ptr<tt::TactileFinger> finger_;
  std::shared_ptr<tt::LockstepSession> session_;
};

TEST_F(PacedFinger, EveryThirdCycleAsksTheFingerAndEveryCycleReachesTheExploration) {
  EchoHook hook;
  CyclePacer pacer(io_, hook, 3);
  pacer.attach(0, session_);
  pacer.attach(5, nullptr);  // no such finger: ignored
  fri::RobotState state;
  std::vector<int> asked_on;
  for (int c = 0; c < 30; ++c) {
    const std::uint64_t before = requests();
    const std::uint64_t frames = finger_->stats().frames;
    EXPECT_TRUE(pacer.on_cycle(state).has_value());
    if (requests() > before) {
      asked_on.push_back(c);
      read_frame(frames);
    }
  }
  EXPECT_EQ(asked_on, (std::vector<int>{0, 3, 6, 9, 12, 15, 18, 21, 24, 27}));
  EXPECT_EQ(hook.cycles, 30);
  EXPECT_EQ(finger_->stats().frames, 10U);
}

// A cycle whose request is due while the last frame is still on its way asks on the next cycle
// after it came (the count does not restart from the cycle that could not ask).
TEST_F(PacedFinger, ACycleThatCannotAskLeavesItToTheNext) {
  EchoHook hook;
  CyclePacer pacer(io_, hook, 2);
  pacer.attach(0, session_);
  fri::RobotState state;
  const std::uint64_t frames = finger_->stats().frames;
  pacer.on_cycle(state);  // cycle 0: asks
  EXPECT_EQ(requests(), 1U);
  pacer.on_cycle(state);  // 1: not due
  pacer.on_cycle(state);  // 2: due, but the frame of cycle 0 has not been read
  EXPECT_EQ(requests(), 1U);
  read_frame(frames);
  pacer.on_cycle(state);  // 3: asks
  EXPECT_EQ(requests(), 2U);
  EXPECT_EQ(hook.cycles, 4);
}

// The gripper's script on the emulator (two fingertip ports, one answer per 20 ms of the
// gripper's stepped clock); the session's own pace (a minute after connecting) out of the way:
// every 0xB0 is the pacer's.
class PacedScript : public ::testing::Test {
 protected:
  void SetUp() override {
    palpa::sim::Wsg50EmulatorConfig cfg;
    cfg.start_referenced = true;
    cfg.script = palpa::sim::ScriptLayout::kTactilePorts;
    cfg.script_period = 0.02;
    cfg.tactile = [] { return std::array<std::uint8_t, palpa::wsg50::kTactileFrameSize>{}; };
    cfg.tactile_port1 = cfg.tactile;
    emulator_ = std::make_unique<palpa::sim::Wsg50Emulator>(
        io_, cfg, std::make_unique<palpa::sim::KinematicFingerModel>(), clock_);
    ASSERT_TRUE(emulator_->start().ok());
    palpa::wsg50::SessionConfig c;
    c.transport = palpa::transport::TcpOptions{"127.0.0.1", emulator_->tcp_port(), true};
    c.script_poll_period_ms = 60000;
    c.script_cycle_fallback = std::chrono::hours(1);
    session_ = std::make_unique<palpa::wsg50::Session>(io_, c);
    session_->on_tactile([this](int, std::span<const std::uint8_t, palpa::wsg50::kTactileFrameSize>,
                                palpa::wsg50::Timestamp) { ++frames_; });
    session_->start();
    ASSERT_TRUE(palpa::test::run_until(io_, [&] {
      return session_->connection_state() == palpa::wsg50::ConnectionState::kConnected;
    }));
  }
  void TearDown() override { session_->on_tactile({}); }
  std::uint64_t requests() const { return emulator_->script_requests(); }
  // Runs what the cycle posted (the pacer's handler sends the 0xB0) and gives it time to arrive.
  void after_cycle() {
    io_.restart();
    io_.run_for(20ms);
  }
  // The script answers the 0xB0 on its way: both ports' frames, and the request's completion run.
  void answer() {
    clock_->advance_to(clock_->now() + 0.02);
    const int before = frames_;
    ASSERT_TRUE(palpa::test::run_until(io_, [&] { return frames_ == before + 2; }));
    io_.restart();
    io_.poll();
  }

  palpa::asio::io_context io_;
  std::shared_ptr<palpa::sim::SteppedClock> clock_ = std::make_shared<palpa::sim::SteppedClock>();
  std::unique_ptr<palpa::sim::Wsg50Emulator> emulator_;
  std::unique_ptr<palpa::wsg50::Session> session_;
  int frames_ = 0;
};

TEST_F(PacedScript, EveryFourthCycleHasTheScriptsRequestSent) {
  EchoHook hook;
  CyclePacer pacer(io_, hook, 1);
  pacer.attach_script(*session_, 4);
  fri::RobotState state;
  std::vector<int> asked_on;
  for (int c = 0; c < 17; ++c) {
    const std::uint64_t before = requests();
    EXPECT_TRUE(pacer.on_cycle(state).has_value());
    after_cycle();
    if (requests() > before) {
      asked_on.push_back(c);
      answer();
    }
  }
  EXPECT_EQ(asked_on, (std::vector<int>{0, 4, 8, 12, 16}));
  EXPECT_EQ(hook.cycles, 17);
  EXPECT_EQ(frames_, 10);
}

// A cycle whose 0xB0 is due while the last is unanswered asks again on the next cycle.
TEST_F(PacedScript, ACycleThatFindsTheLastUnansweredLeavesItToTheNext) {
  EchoHook hook;
  CyclePacer pacer(io_, hook, 1);
  pacer.attach_script(*session_, 2);
  fri::RobotState state;
  pacer.on_cycle(state);  // cycle 0: asks
  after_cycle();
  EXPECT_EQ(requests(), 1U);
  for (int c = 1; c <= 3; ++c) {  // 2 and 3 due, the answer withheld
    pacer.on_cycle(state);
    after_cycle();
  }
  EXPECT_EQ(requests(), 1U);
  answer();
  pacer.on_cycle(state);  // 4: asks
  after_cycle();
  EXPECT_EQ(requests(), 2U);
}

}  // namespace
