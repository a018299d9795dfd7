// Both fingertips through the gripper's script (fingers[i].transport: wsg_script on both): palpa's
// two-port layout (102 bytes: port 0's frame, then port 1's) through the codec, and the session
// handing each frame to its port; the emulator answering at the script's pace on the gripper's
// clock (one request per script_period, the frames read at the answer); and the polling paced by
// the session's owner (palpad's FRI cycle: poll_script_on_cycle), the session's own pace waiting
// until the owner's calls stop.
#include <gtest/gtest.h>

#include <memory>
#include <utility>
#include <vector>

#include "drivers/wsg50/messages.hpp"
#include "drivers/wsg50/session.hpp"
#include "tests/common/run_until.hpp"
#include "tools/sim/wsg50/emulator.hpp"

namespace palpa::wsg50 {
namespace {

using namespace std::chrono_literals;
using palpa::test::run_until;
using TactileFrame = std::array<std::uint8_t, kTactileFrameSize>;

TactileFrame frame_of(std::uint8_t first) {
  TactileFrame f{};
  for (std::size_t i = 0; i < f.size(); ++i) {
    f[i] = static_cast<std::uint8_t>(first + i);
  }
  return f;
}

TEST(Wsg50ScriptPorts, TheTwoPortLayoutRoundTripsWithPortZeroFirst) {
  const Response r{CommandId::kScriptRead, StatusCode::kSuccess,
                   ScriptTactile{std::nullopt, frame_of(0), frame_of(100)}};
  const auto bytes = encode_response(r);
  ASSERT_EQ(bytes.size(), 2 + 2 * kTactileFrameSize + kFrameOverhead);
  EXPECT_EQ(bytes[6 + 2], 0);         // after the status: port 0's first byte
  EXPECT_EQ(bytes[6 + 2 + 50], 100);  // then port 1's
  auto frame = decode_frame(bytes);
  ASSERT_TRUE(frame.ok());
  auto back = decode_response(*frame);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(*back, r);
  // The one-port layouts stay what they were: no second frame.
  const Response one{CommandId::kScriptRead, StatusCode::kSuccess,
                     ScriptTactile{std::nullopt, frame_of(7), std::nullopt}};
  auto one_back = decode_response(*decode_frame(encode_response(one)));
  ASSERT_TRUE(one_back.ok());
  EXPECT_FALSE(std::get<ScriptTactile>(one_back->data).tactile_port1.has_value());
}

// The emulator on a stepped clock (the world's, in lockstep), running the two-port script with
// the real script's period; the session polls it as palpad's does.
class Wsg50ScriptPortsSession : public ::testing::Test {
 protected:
  void SetUp() override {
    sim::Wsg50EmulatorConfig cfg;
    cfg.start_referenced = true;
    cfg.script = sim::ScriptLayout::kTactilePorts;
    cfg.script_period = 0.02;
    cfg.tactile = [this] { return frame_of(static_cast<std::uint8_t>(reads_[0]++)); };
    cfg.tactile_port1 = [this] { return frame_of(static_cast<std::uint8_t>(100 + reads_[1]++)); };
    emulator_ = std::make_unique<sim::Wsg50Emulator>(
        io_, cfg, std::make_unique<sim::KinematicFingerModel>(), clock_);
    ASSERT_TRUE(emulator_->start().ok());
    SessionConfig c;
    c.transport = transport::TcpOptions{"127.0.0.1", emulator_->tcp_port(), true};
    c.script_poll_period_ms = 1;
    c.script_cycle_fallback = fallback_;
    c.tactile_finger = 1;  // what one-port scripts would be handed to; the layout overrides it
    session_ = std::make_unique<Session>(io_, c);
    session_->on_tactile([this](int port, std::span<const std::uint8_t, kTactileFrameSize> f,
                                Timestamp) { frames_.emplace_back(port, f[0]); });
    session_->start();
  }
  void TearDown() override { session_->on_tactile({}); }

  std::chrono::milliseconds fallback_{50};
  asio::io_context io_;
  std::shared_ptr<sim::SteppedClock> clock_ = std::make_shared<sim::SteppedClock>();
  std::array<int, 2> reads_{};
  std::unique_ptr<sim::Wsg50Emulator> emulator_;
  std::unique_ptr<Session> session_;
  std::vector<std::pair<int, std::uint8_t>> frames_;  // (port, the frame's first byte)
};

TEST_F(Wsg50ScriptPortsSession, EachAnswerCarriesBothPortsReadWhenTheScriptAnswers) {
  ASSERT_TRUE(run_until(io_, [&] { return emulator_->script_requests() == 1; }));
  // The script has not answered yet: no gripper time has passed, no fingertip was read.
  clock_->advance_to(0.019);
  io_.poll();
  EXPECT_TRUE(frames_.empty());
  EXPECT_EQ(reads_, (std::array<int, 2>{0, 0}));
  clock_->advance_to(0.02);
  ASSERT_TRUE(run_until(io_, [&] { return frames_.size() == 2; }));
  EXPECT_EQ(frames_[0], (std::pair<int, std::uint8_t>{0, 0}));
  EXPECT_EQ(frames_[1], (std::pair<int, std::uint8_t>{1, 100}));

  // The session polls on (one request outstanding): each script_period of gripper time one more
  // answer, each fingertip read once per answer.
  for (std::size_t k = 1; k < 5; ++k) {
    ASSERT_TRUE(run_until(io_, [&] { return emulator_->script_requests() == 1U + k; }));
    clock_->advance_to(clock_->now() + 0.02);
    ASSERT_TRUE(run_until(io_, [&] { return frames_.size() == 2U + 2U * k; }));
  }
  EXPECT_EQ(emulator_->script_requests(), 5U);
  EXPECT_EQ(reads_, (std::array<int, 2>{5, 5}));
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    const auto k = static_cast<std::uint8_t>(i / 2);
    const auto first = static_cast<std::uint8_t>(i % 2 == 0 ? k : 100 + k);
    EXPECT_EQ(frames_[i], (std::pair<int, std::uint8_t>{static_cast<int>(i % 2), first})) << i;
  }
}

// Requests that come faster than the script answers queue behind each other: one answer per
// period, in order, whatever the host does meanwhile.
TEST_F(Wsg50ScriptPortsSession, RequestsQueueBehindTheScriptOnePerPeriod) {
  ASSERT_TRUE(run_until(io_, [&] { return emulator_->script_requests() == 1; }));
  // While the poll's 0xB0 waits, a velocity and then a position goal (other ids: the session keeps
  // one request per id outstanding).
  std::vector<int> answered;
  const auto handler = [&answered](int k) {
    return [&answered, k](const GripperResult<Response>& r) {
      EXPECT_TRUE(r.ok()) << r.error().describe();
      answered.push_back(k);
    };
  };
  session_->script(req::ScriptVelocity{0, 0.0F, 0.0F}, handler(0));
  session_->script(req::ScriptPosition{0, 50.0F, 20.0F}, handler(1));
  ASSERT_TRUE(run_until(io_, [&] { return emulator_->script_requests() == 3; }));
  clock_->advance_to(0.02);  // the poll's answer
  ASSERT_TRUE(run_until(io_, [&] { return frames_.size() == 2; }));
  EXPECT_TRUE(answered.empty());
  clock_->advance_to(0.04);
  ASSERT_TRUE(run_until(io_, [&] { return answered.size() == 1; }));
  clock_->advance_to(0.06);
  ASSERT_TRUE(run_until(io_, [&] { return answered.size() == 2; }));
  EXPECT_EQ(answered, (std::vector<int>{0, 1}));
}

// Paced by the owner: once it has called, the session's own pace (1 ms here) waits for the whole
// fallback (an hour here), so every 0xB0 after the session's first is the owner's; one is on its
// way at a time.
class Wsg50ScriptOnCycle : public Wsg50ScriptPortsSession {
 protected:
  Wsg50ScriptOnCycle() { fallback_ = std::chrono::hours(1); }
};

TEST_F(Wsg50ScriptOnCycle, OnceTheOwnerPacesThePollingTheSessionWaitsForIt) {
  // The session's own first 0xB0, a period after connecting; the owner's call finds it on its way.
  ASSERT_TRUE(run_until(io_, [&] { return emulator_->script_requests() == 1; }));
  EXPECT_FALSE(session_->poll_script_on_cycle());
  clock_->advance_to(0.02);
  ASSERT_TRUE(run_until(io_, [&] { return frames_.size() == 2; }));
  // Answered: the own pace would ask again a millisecond later; it waits for the owner.
  io_.run_for(100ms);
  io_.restart();
  EXPECT_EQ(emulator_->script_requests(), 1U);
  for (std::size_t k = 1; k < 4; ++k) {
    // Taken once the last answer's completion has run (the frames come with the read before it).
    ASSERT_TRUE(run_until(io_, [&] { return session_->poll_script_on_cycle(); })) << k;
    EXPECT_FALSE(session_->poll_script_on_cycle()) << k;  // one outstanding
    ASSERT_TRUE(run_until(io_, [&] { return emulator_->script_requests() == 1U + k; }));
    EXPECT_EQ(emulator_->script_requests(), 1U + k);
    clock_->advance_to(clock_->now() + 0.02);
    ASSERT_TRUE(run_until(io_, [&] { return frames_.size() == 2U + 2U * k; }));
  }
  io_.run_for(50ms);
  EXPECT_EQ(emulator_->script_requests(), 4U);
}

// The owner's calls stop (no FRI stream): after the fallback the session polls on its own again.
class Wsg50ScriptCyclesStop : public Wsg50ScriptPortsSession {
 protected:
  Wsg50ScriptCyclesStop() { fallback_ = 20ms; }
};

TEST_F(Wsg50ScriptCyclesStop, TheSessionsOwnPaceResumesAfterTheFallback) {
  ASSERT_TRUE(run_until(io_, [&] { return emulator_->script_requests() == 1; }));
  EXPECT_FALSE(session_->poll_script_on_cycle());  // the owner paces from here on
  clock_->advance_to(0.02);
  ASSERT_TRUE(run_until(io_, [&] { return frames_.size() == 2; }));
  ASSERT_TRUE(run_until(io_, [&] { return emulator_->script_requests() == 2; }));
  clock_->advance_to(0.04);
  ASSERT_TRUE(run_until(io_, [&] { return frames_.size() == 4; }));
}

}  // namespace
}  // namespace palpa::wsg50
