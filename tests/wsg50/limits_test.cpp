// The session's gripper limits against the emulator (session.hpp "Limits", protocols.md §1.7
// 0x32–0x36): set and read back on every connect, a read-back that differs is a limits fault, and
// every force limit sent is clamped to the configured ceiling.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <optional>

#include "drivers/wsg50/session.hpp"
#include "tests/common/run_until.hpp"
#include "tools/sim/wsg50/emulator.hpp"

namespace palpa::wsg50 {
namespace {

using namespace std::chrono_literals;
using palpa::test::run_until;

class Wsg50LimitsTest : public ::testing::Test {
 protected:
  void start_emulator(sim::Wsg50EmulatorConfig cfg = {}) {
    cfg.start_referenced = true;
    emulator_ = std::make_unique<sim::Wsg50Emulator>(io_, cfg);
    auto started = emulator_->start();
    ASSERT_TRUE(started.ok()) << started.error().message;
  }
  SessionConfig config(double ceiling) const {
    SessionConfig c;
    c.transport = transport::TcpOptions{"127.0.0.1", emulator_->tcp_port(), true};
    c.backoff_initial = 20ms;
    c.backoff_max = 200ms;
    c.force_ceiling = ceiling;
    return c;
  }
  // Connects and waits until the limits are no longer pending.
  void connect(SessionConfig c) {
    session_ = std::make_unique<Session>(io_, std::move(c));
    session_->start();
    ASSERT_TRUE(run_until(io_, [&] {
      return session_->connection_state() == ConnectionState::kConnected &&
             session_->state().limits != LimitsState::kPending;
    }));
  }
  GripperResult<void> wait(std::optional<GripperResult<void>>& slot) {
    EXPECT_TRUE(run_until(io_, [&] { return slot.has_value(); }));
    return slot.value_or(fail(GripperError{GripperError::Kind::kTimeout, {}, {}, "hang guard"}));
  }
  void TearDown() override {
    if (session_) {
      bool closed = false;
      session_->shutdown([&] { closed = true; });
      run_until(
          io_, [&] { return closed; }, 3s);
    }
  }

  asio::io_context io_;
  std::unique_ptr<sim::Wsg50Emulator> emulator_;
  std::unique_ptr<Session> session_;
};

TEST_F(Wsg50LimitsTest, ConnectSetsTheForceLimitAndReadsItBack) {
  start_emulator();
  EXPECT_EQ(emulator_->force_limit(), 40.0);  // the emulator's power-up default
  EXPECT_FALSE(emulator_->soft_limits().has_value());
  connect(config(20.0));
  const GripperState& s = session_->state();
  EXPECT_EQ(s.limits, LimitsState::kVerified) << s.limits_fault;
  EXPECT_EQ(emulator_->force_limit(), 20.0);
  ASSERT_TRUE(s.force_limit.has_value());
  EXPECT_EQ(*s.force_limit, 20.0);
  EXPECT_FALSE(s.soft_limits.has_value());
  EXPECT_FALSE(emulator_->soft_limits().has_value());  // not configured: left alone
  EXPECT_EQ(s.force_clamps, 0U);
}

TEST_F(Wsg50LimitsTest, ConnectSetsTheSoftLimitsAndReadsThemBack) {
  start_emulator();
  auto c = config(20.0);
  c.soft_limits = std::pair{0.005, 0.1};
  connect(c);
  const GripperState& s = session_->state();
  EXPECT_EQ(s.limits, LimitsState::kVerified) << s.limits_fault;
  ASSERT_TRUE(emulator_->soft_limits().has_value());
  EXPECT_FLOAT_EQ(emulator_->soft_limits()->minus_mm, 5.0F);
  EXPECT_FLOAT_EQ(emulator_->soft_limits()->plus_mm, 100.0F);
  ASSERT_TRUE(s.soft_limits.has_value());
  EXPECT_NEAR(s.soft_limits->first, 0.005, 1e-9);
  EXPECT_NEAR(s.soft_limits->second, 0.1, 1e-9);
}

TEST_F(Wsg50LimitsTest, WithoutACeilingNothingIsSetOrClamped) {
  start_emulator();
  auto c = config(20.0);
  c.force_ceiling.reset();
  connect(c);
  EXPECT_EQ(session_->state().limits, LimitsState::kNotConfigured);
  EXPECT_EQ(emulator_->force_limit(), 40.0);
  std::optional<GripperResult<void>> set;
  session_->set_force_limit(70.0, [&](GripperResult<void> r) { set.emplace(std::move(r)); });
  ASSERT_TRUE(wait(set).ok());
  EXPECT_EQ(emulator_->force_limit(), 70.0);
  EXPECT_EQ(session_->state().force_clamps, 0U);
}

// The emulator clamps a force above its nominal force, as a gripper with a smaller range would:
// the value read back differs from the one asked.
TEST_F(Wsg50LimitsTest, AReadBackThatDiffersIsALimitsFault) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.limits.nominal_force = 15.0F;
  start_emulator(cfg);
  connect(config(20.0));
  const GripperState& s = session_->state();
  EXPECT_EQ(s.limits, LimitsState::kFault);
  EXPECT_EQ(s.limits_fault_item, LimitItem::kForceLimit);
  EXPECT_EQ(s.limits_fault, "force limit: asked 20 N, the gripper reads back 15 N");
  ASSERT_TRUE(s.force_limit.has_value());
  EXPECT_EQ(*s.force_limit, 15.0);
  // The link stays up (dropping it would mean FAST STOP on a real gripper, §1.11).
  EXPECT_EQ(session_->connection_state(), ConnectionState::kConnected);
}

TEST_F(Wsg50LimitsTest, RefusedSoftLimitsAreALimitsFault) {
  start_emulator();
  auto c = config(20.0);
  c.soft_limits = std::pair{0.1, 0.05};  // minus above plus: E_INVALID_PARAMETER
  connect(c);
  const GripperState& s = session_->state();
  EXPECT_EQ(s.limits, LimitsState::kFault);
  EXPECT_EQ(s.limits_fault_item, LimitItem::kSoftLimitMinus);
  EXPECT_NE(s.limits_fault.find("soft limits: setting 100 mm / 50 mm was refused"),
            std::string::npos)
      << s.limits_fault;
  EXPECT_NE(s.limits_fault.find("E_INVALID_PARAMETER"), std::string::npos) << s.limits_fault;
}

TEST_F(Wsg50LimitsTest, EveryForceLimitAboveTheCeilingIsClamped) {
  start_emulator();
  connect(config(20.0));
  std::optional<GripperResult<void>> set;
  session_->set_force_limit(35.0, [&](GripperResult<void> r) { set.emplace(std::move(r)); });
  ASSERT_TRUE(wait(set).ok());
  EXPECT_EQ(emulator_->force_limit(), 20.0);
  EXPECT_EQ(session_->state().force_clamps, 1U);

  std::optional<GripperResult<void>> below;
  session_->set_force_limit(8.0, [&](GripperResult<void> r) { below.emplace(std::move(r)); });
  ASSERT_TRUE(wait(below).ok());
  EXPECT_EQ(emulator_->force_limit(), 8.0);
  EXPECT_EQ(session_->state().force_clamps, 1U);

  // A grasp's force limit, and a raw 0x32 through request(), take the same path.
  std::optional<GripperResult<void>> grasped;
  session_->grasp(0.02, 0.05, 60.0, [&](GripperResult<void> r) { grasped.emplace(std::move(r)); });
  (void)wait(grasped);  // no part: the outcome is the gripper's, the force limit was sent first
  EXPECT_EQ(emulator_->force_limit(), 20.0);
  EXPECT_EQ(session_->state().force_clamps, 2U);
  std::optional<GripperResult<Response>> raw;
  session_->request(req::SetForceLimit{75.0F},
                    [&](GripperResult<Response> r) { raw.emplace(std::move(r)); });
  ASSERT_TRUE(run_until(io_, [&] { return raw.has_value(); }));
  ASSERT_TRUE(raw->ok()) << raw->error().describe();
  EXPECT_EQ(emulator_->force_limit(), 20.0);
  EXPECT_EQ(session_->state().force_clamps, 3U);
}

TEST_F(Wsg50LimitsTest, AReconnectSetsTheLimitsAgain) {
  start_emulator();
  connect(config(20.0));
  ASSERT_EQ(session_->state().limits, LimitsState::kVerified);
  const std::uint16_t port = emulator_->tcp_port();
  emulator_.reset();  // switched off; it powers up at its default again
  ASSERT_TRUE(
      run_until(io_, [&] { return session_->connection_state() == ConnectionState::kFaulted; }));
  EXPECT_EQ(session_->state().limits, LimitsState::kPending);
  sim::Wsg50EmulatorConfig cfg;
  cfg.tcp_port = port;
  start_emulator(cfg);
  EXPECT_EQ(emulator_->force_limit(), 40.0);
  ASSERT_TRUE(run_until(io_, [&] {
    return session_->state().connects == 2 && session_->state().limits == LimitsState::kVerified;
  })) << session_->state().limits_fault;
  EXPECT_EQ(emulator_->force_limit(), 20.0);
}

}  // namespace
}  // namespace palpa::wsg50
