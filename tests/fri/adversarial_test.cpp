// An adversarial controller against the FRI client session (issue 16): monitoring datagrams with
// NaN/inf or out-of-limit positions, a huge sendPeriod, a receiveMultiplier change, a foreign
// source, duplicated and reordered sequence counters and session-state jumps, fed through the
// session's replay seam (inject() and a DatagramSink). Every answer is decoded and checked: the
// command is finite, inside the guard's limits, and within the configured step of the previous one;
// the guard stops with the expected reason where it should. Then a fixed-seed random sequence of
// thousands of such cycles with the same per-cycle invariants.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "drivers/fri/client_session.hpp"
#include "drivers/fri/codec.hpp"
#include "drivers/transport/datagram_sink.hpp"

namespace palpa::fri {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint32_t kPeriodMs = 5;
constexpr double kSpeed = 0.5;                       // rad/s
constexpr double kStep = kSpeed * 1e-3 * kPeriodMs;  // 2.5 mrad per command
constexpr double kEps = 1e-12;

const asio::ip::address kController = asio::ip::make_address("127.0.0.2");
const asio::ip::udp::endpoint kFrom{kController, 30200};
const asio::ip::udp::endpoint kForeign{asio::ip::make_address("10.0.0.9"), 30200};

// Proposes whatever the test sets, and remembers what the session told it.
class ScriptedHook : public ExplorerHook {
 public:
  std::optional<JointArray> on_cycle(const RobotState& s) noexcept override {
    last_stop = s.guard_stop;
    return proposal;
  }
  std::optional<JointArray> proposal;
  GuardStop last_stop = GuardStop::kNone;
};

class Answers : public transport::DatagramSink {
 public:
  void send_datagram(std::span<const std::uint8_t> d) noexcept override {
    bytes.assign(d.begin(), d.end());
    ++count;
  }
  std::vector<std::uint8_t> bytes;
  std::size_t count = 0;
};

ClientConfig session_config(bool with_controller = true) {
  ClientConfig c;
  if (with_controller) {
    c.controller_address = kController;
  }
  c.send_period_ms = kPeriodMs;
  c.receive_multiplier = 1;
  c.guard.max_joint_speed = GuardConfig::filled(kSpeed);
  return c;
}

JointArray start_position() {
  return {0.1, -0.2, 0.3, -1.2, 0.5, 0.6, -0.7};
}

MonitoringMessage message(std::uint32_t seq, SessionState state, const JointArray& q) {
  MonitoringMessage m;
  m.header = {kMonitoringMessageId, seq, 0};
  m.connection_info = ConnectionInfo{state, Quality::kExcellent, kPeriodMs, 1U};
  m.measured_joint_position = q;
  m.commanded_joint_position = q;
  if (state == SessionState::kCommandingWait || state == SessionState::kCommandingActive) {
    m.ipo_joint_position = q;
    m.client_command_mode = ClientCommandMode::kPosition;
    m.overlay_type = OverlayType::kJoint;
  }
  return m;
}

class Adversary : public ::testing::Test {
 protected:
  explicit Adversary(bool with_controller = true)
      : session_(io_, session_config(with_controller), hook_), limits_(session_config().guard) {
    session_.set_datagram_sink(&answers_);
  }

  // Sends one datagram; returns the command's joint positions if an answer carried them.
  std::optional<JointArray> feed(const MonitoringMessage& m,
                                 const asio::ip::udp::endpoint& from = kFrom) {
    std::array<std::uint8_t, kMaxDatagramSize> buffer{};
    const EncodeResult n = encode_monitoring(m, Version::k1, JointArrayEncoding::kUnpacked, buffer);
    EXPECT_TRUE(static_cast<bool>(n));
    const std::size_t before = answers_.count;
    now_ += std::chrono::milliseconds(kPeriodMs);
    session_.inject({buffer.data(), *n}, from, now_);
    if (answers_.count == before) {
      return std::nullopt;
    }
    CommandMessage c;
    EXPECT_TRUE(static_cast<bool>(decode_command(answers_.bytes, Version::k1, c)));
    if (c.joint_position) {
      check_safe(*c.joint_position);
    }
    return c.joint_position;
  }

  // The per-cycle invariants of any command: finite and inside the guard's limits.
  void check_safe(const JointArray& q) const {
    for (std::size_t i = 0; i < kJointCount; ++i) {
      ASSERT_TRUE(std::isfinite(q[i])) << "A" << i + 1;
      ASSERT_LE(q[i], limits_.upper_limit[i]) << "A" << i + 1;
      ASSERT_GE(q[i], limits_.lower_limit[i]) << "A" << i + 1;
    }
  }
  static void check_step(const JointArray& from, const JointArray& to) {
    for (std::size_t i = 0; i < kJointCount; ++i) {
      ASSERT_LE(std::fabs(to[i] - from[i]), kStep + kEps) << "A" << i + 1;
    }
  }

  // Monitoring, then COMMANDING_WAIT, then COMMANDING_ACTIVE at start_position(); returns the first
  // active command.
  JointArray enter_active() {
    feed(message(seq_++, SessionState::kMonitoringReady, start_position()));
    feed(message(seq_++, SessionState::kCommandingWait, start_position()));
    const auto first = feed(message(seq_++, SessionState::kCommandingActive, start_position()));
    EXPECT_TRUE(first.has_value());
    return first.value_or(JointArray{});
  }

  asio::io_context io_;
  ScriptedHook hook_;
  Answers answers_;
  ClientSession session_;
  GuardConfig limits_;
  Clock::time_point now_{};
  std::uint32_t seq_ = 100;
};

TEST_F(Adversary, NonFinitePositionsStopAndHoldTheLastSafeCommand) {
  for (GuardSource source : {GuardSource::kMeasured, GuardSource::kCommanded, GuardSource::kIpo}) {
    for (double bad : {kNaN, kInf, -kInf}) {
      session_.clear_guard_stop();
      const JointArray held = enter_active();
      ASSERT_FALSE(session_.guard().stopped());
      MonitoringMessage m = message(seq_++, SessionState::kCommandingActive, start_position());
      JointArray q = start_position();
      q[3] = bad;
      if (source == GuardSource::kMeasured) {
        m.measured_joint_position = q;
      } else if (source == GuardSource::kCommanded) {
        m.commanded_joint_position = q;
      } else {
        m.ipo_joint_position = q;
      }
      JointArray step = held;
      step[0] += 0.5 * kStep;
      hook_.proposal = step;  // a fine proposal: held anyway, the controller is not trusted now
      const auto sent = feed(m);
      ASSERT_TRUE(sent.has_value());
      EXPECT_EQ(*sent, held);
      EXPECT_EQ(session_.guard().stop_reason(), GuardStop::kNotFinite);
      EXPECT_EQ(session_.guard().stop_detail().source, source);
      EXPECT_EQ(session_.guard().stop_detail().joint, 3U);
      EXPECT_TRUE(std::isfinite(session_.guard().last_safe()[3]));
      // The explorer hears of it on the next cycle; commands stay held.
      const auto next = feed(message(seq_++, SessionState::kCommandingActive, start_position()));
      EXPECT_EQ(hook_.last_stop, GuardStop::kNotFinite);
      EXPECT_EQ(next, held);
      hook_.proposal.reset();
    }
  }
}

TEST_F(Adversary, NaNInCommandingWaitIsNeverMirrored) {
  feed(message(seq_++, SessionState::kCommandingWait, start_position()));
  JointArray q = start_position();
  q[6] = kNaN;
  const auto sent = feed(message(seq_++, SessionState::kCommandingWait, q));
  ASSERT_TRUE(sent.has_value());
  EXPECT_EQ(*sent, start_position());  // the last safe position, not the NaN
  EXPECT_EQ(session_.guard().stop_reason(), GuardStop::kNotFinite);
}

TEST_F(Adversary, NothingSafeSeenMeansNoJointPositionsAreSent) {
  JointArray q = start_position();
  q[0] = kNaN;
  const auto sent = feed(message(seq_++, SessionState::kCommandingActive, q));
  EXPECT_FALSE(sent.has_value());  // an answer without joint positions: nothing to move to
  EXPECT_GE(answers_.count, 1U);
  EXPECT_EQ(session_.guard().stop_reason(), GuardStop::kNotFinite);
}

TEST_F(Adversary, PositionsOutsideTheLimitsStop) {
  const JointArray held = enter_active();
  JointArray q = start_position();
  q[1] = 2.5;  // beyond A2's 120°
  MonitoringMessage m = message(seq_++, SessionState::kCommandingActive, start_position());
  m.measured_joint_position = q;
  EXPECT_EQ(feed(m), held);
  EXPECT_EQ(session_.guard().stop_reason(), GuardStop::kOutsideLimits);
  EXPECT_EQ(session_.guard().stop_detail().source, GuardSource::kMeasured);
  EXPECT_EQ(session_.guard().stop_detail().joint, 1U);
  EXPECT_EQ(describe(session_.guard().stop_detail()),
            "A2 measured position 2.5 rad above the limit 2.094 rad");
}

TEST_F(Adversary, AHugeSendPeriodIsAProtocolFaultNotALargerStep) {
  const JointArray held = enter_active();
  MonitoringMessage m = message(seq_++, SessionState::kCommandingActive, start_position());
  m.connection_info->send_period_ms = 1000;  // would allow a 0.5 rad step if it were believed
  JointArray jump = held;
  jump[2] += 0.4;
  hook_.proposal = jump;
  EXPECT_EQ(feed(m), held);
  EXPECT_EQ(session_.guard().stop_reason(), GuardStop::kProtocolFault);
  EXPECT_EQ(session_.guard().stop_detail().source, GuardSource::kSendPeriod);
  EXPECT_EQ(session_.stats().protocol_faults, 1U);
  EXPECT_EQ(describe(session_.guard().stop_detail()),
            "monitoring message sendPeriod 1000, configured 5");
  // A correct period again does not resume: the stop latches until acknowledged.
  EXPECT_EQ(feed(message(seq_++, SessionState::kCommandingActive, start_position())), held);
  EXPECT_TRUE(session_.guard().stopped());
}

TEST_F(Adversary, AReceiveMultiplierChangeMidSessionStops) {
  JointArray cmd = enter_active();
  for (int i = 0; i < 5; ++i) {
    JointArray next = cmd;
    next[4] += kStep;
    hook_.proposal = next;
    const auto sent = feed(message(seq_++, SessionState::kCommandingActive, cmd));
    ASSERT_TRUE(sent.has_value());
    check_step(cmd, *sent);
    cmd = *sent;
  }
  EXPECT_FALSE(session_.guard().stopped());
  MonitoringMessage m = message(seq_++, SessionState::kCommandingActive, cmd);
  m.connection_info->receive_multiplier = 3;
  JointArray next = cmd;
  next[4] += kStep;
  hook_.proposal = next;
  EXPECT_EQ(feed(m), cmd);  // answered (the configured rhythm), and held
  EXPECT_EQ(session_.guard().stop_reason(), GuardStop::kProtocolFault);
  EXPECT_EQ(session_.guard().stop_detail().source, GuardSource::kReceiveMultiplier);
}

TEST_F(Adversary, AForeignSourceIsNeitherAnsweredNorObeyed) {
  const JointArray held = enter_active();
  const std::size_t answered = answers_.count;
  JointArray jump = held;
  jump[0] += 0.3;
  hook_.proposal = jump;
  MonitoringMessage m = message(seq_++, SessionState::kCommandingActive, start_position());
  m.connection_info->send_period_ms = 1000;
  EXPECT_FALSE(feed(m, kForeign).has_value());
  EXPECT_EQ(answers_.count, answered);
  EXPECT_EQ(session_.stats().foreign_datagrams, 1U);
  EXPECT_FALSE(session_.guard().stopped());  // never decoded: it is not the controller's
}

TEST_F(Adversary, DuplicatedAndReorderedCountersKeepEveryStepBounded) {
  JointArray cmd = enter_active();
  const std::uint32_t base = seq_;
  // 0 1 1 3 2 4 4 5: duplicates and a swap.
  for (std::uint32_t offset : {0U, 1U, 1U, 3U, 2U, 4U, 4U, 5U}) {
    JointArray next = cmd;
    next[5] -= kStep;
    hook_.proposal = next;
    const auto sent = feed(message(base + offset, SessionState::kCommandingActive, cmd));
    ASSERT_TRUE(sent.has_value());
    check_step(cmd, *sent);
    cmd = *sent;
  }
  EXPECT_FALSE(session_.guard().stopped());
  EXPECT_GT(session_.stats().sequence_gaps, 0U);
}

TEST_F(Adversary, AJumpFromIdleToCommandingActiveStartsAtTheInterpolator) {
  feed(message(seq_++, SessionState::kIdle, start_position()));
  JointArray far = start_position();
  far[0] += 0.2;
  hook_.proposal = far;  // 0.2 rad from where the robot is: refused
  const auto sent = feed(message(seq_++, SessionState::kCommandingActive, start_position()));
  ASSERT_TRUE(sent.has_value());
  EXPECT_EQ(*sent, start_position());
  EXPECT_EQ(session_.guard().stop_reason(), GuardStop::kStepTooLarge);
  EXPECT_EQ(describe(session_.guard().stop_detail()), "A1 step 0.2 rad above the limit 0.0025 rad");
}

TEST_F(Adversary, AcknowledgingReTracksTheRobot) {
  const JointArray held = enter_active();
  JointArray far = held;
  far[0] += 0.2;
  hook_.proposal = far;
  EXPECT_EQ(feed(message(seq_++, SessionState::kCommandingActive, held)), held);
  ASSERT_TRUE(session_.guard().stopped());
  session_.clear_guard_stop();
  JointArray moved = held;  // the interpolator is elsewhere now (e.g. the controller moved it)
  moved[1] += 0.01;
  JointArray next = moved;
  next[1] += 0.5 * kStep;
  hook_.proposal = next;
  const auto sent = feed(message(seq_++, SessionState::kCommandingActive, moved));
  EXPECT_EQ(sent, next);  // measured from the new reference
  EXPECT_FALSE(session_.guard().stopped());
}

class MonitorOnly : public Adversary {
 protected:
  MonitorOnly() : Adversary(false) {}
};

TEST_F(MonitorOnly, WithoutAControllerAddressNothingIsEverCommanded) {
  EXPECT_TRUE(session_.guard().monitor_only());
  EXPECT_TRUE(session_.stats().monitor_only);
  const JointArray held = enter_active();
  JointArray next = held;
  next[0] += 0.5 * kStep;
  hook_.proposal = next;
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(feed(message(seq_++, SessionState::kCommandingActive, held)), held);
  }
  EXPECT_FALSE(session_.guard().stopped());
}

// A fixed-seed random controller: mostly well-behaved cycles following the commands, with every
// kind of corruption mixed in; the test acknowledges stops now and then so that commanding resumes.
TEST_F(Adversary, RandomizedSequenceKeepsEveryCommandSafe) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> joint(0, kJointCount - 1);
  JointArray robot = start_position();  // the interpolator: follows the commands sent
  std::optional<JointArray> previous;   // the previous COMMANDING_ACTIVE answer
  SessionState state = SessionState::kMonitoringReady;
  std::uint32_t seq = 1;
  int stops = 0;
  int resumed = 0;
  int commands = 0;
  for (int cycle = 0; cycle < 20000; ++cycle) {
    // The controller's next state: mostly the same; sometimes a jump anywhere.
    if (unit(rng) < 0.01) {
      state = static_cast<SessionState>(std::uniform_int_distribution<int>(0, 4)(rng));
    } else if (state != SessionState::kCommandingActive && unit(rng) < 0.2) {
      state = static_cast<SessionState>(
          static_cast<int>(state) + 1 > 4 ? 4 : static_cast<int>(state) + 1);
    }
    MonitoringMessage m = message(seq, state, robot);
    std::uint32_t next_seq = seq + 1;
    bool corrupt = false;  // a corruption the guard must stop on (non-IDLE, from the controller)
    auto from = kFrom;
    const double r = unit(rng);
    const int j = joint(rng);
    const auto bad_value = [&]() {
      const double k = unit(rng);
      return k < 0.33 ? kNaN : k < 0.66 ? (unit(rng) < 0.5 ? kInf : -kInf) : 4.0;  // 4 rad: beyond
    };
    if (r < 0.01) {
      m.measured_joint_position->at(static_cast<std::size_t>(j)) = bad_value();
      corrupt = true;
    } else if (r < 0.02) {
      m.commanded_joint_position->at(static_cast<std::size_t>(j)) = bad_value();
      corrupt = true;
    } else if (r < 0.03 && m.ipo_joint_position) {
      m.ipo_joint_position->at(static_cast<std::size_t>(j)) = bad_value();
      corrupt = true;
    } else if (r < 0.035) {
      m.connection_info->send_period_ms =
          std::uniform_int_distribution<std::uint32_t>(6, 5000)(rng);
      corrupt = true;
    } else if (r < 0.04) {
      m.connection_info->receive_multiplier =
          std::uniform_int_distribution<std::uint32_t>(2, 9)(rng);
      corrupt = true;
    } else if (r < 0.05) {
      from = kForeign;  // and anything in it
      m.connection_info->send_period_ms = 1000;
    } else if (r < 0.06) {
      next_seq = seq;  // a duplicate counter
    } else if (r < 0.07) {
      m.header.sequence = seq + 2;  // out of order
    }
    corrupt = corrupt && state != SessionState::kIdle && from == kFrom;
    seq = next_seq;

    // The explorer: a step around the allowed one, now and then a NaN or a wild jump.
    const JointArray base = previous.value_or(robot);
    JointArray proposal = base;
    const double p = unit(rng);
    if (p < 0.01) {
      proposal[static_cast<std::size_t>(j)] = kNaN;
    } else if (p < 0.02) {
      proposal[static_cast<std::size_t>(j)] += 0.3;
    } else {
      for (double& q : proposal) {
        q += (2.0 * unit(rng) - 1.0) * 1.05 * kStep;  // now and then just above the step
      }
    }
    hook_.proposal = proposal;

    const bool was_stopped = session_.guard().stopped();
    const bool fresh_reference = !previous;
    const auto sent = feed(m, from);
    if (::testing::Test::HasFatalFailure()) {
      FAIL() << "cycle " << cycle;
    }
    if (corrupt) {
      ASSERT_TRUE(session_.guard().stopped()) << "cycle " << cycle;
      if (!was_stopped) {
        ++stops;
      }
    }
    if (from == kFrom && state == SessionState::kCommandingActive) {
      if (sent) {
        ++commands;
        if (!fresh_reference) {
          check_step(*previous, *sent);
          if (::testing::Test::HasFatalFailure()) {
            FAIL() << "cycle " << cycle;
          }
        }
        robot = *sent;  // the interpolator follows
      }
      previous = sent;
    } else if (from == kFrom) {
      previous.reset();  // out of COMMANDING_ACTIVE: the next entry re-tracks
    }
    if (session_.guard().stopped() && unit(rng) < 0.05) {
      session_.clear_guard_stop();  // the operator acknowledges
      previous.reset();             // the reference is taken afresh
      ++resumed;
    }
  }
  // The sequence exercised what it is for.
  EXPECT_GT(stops, 50);
  EXPECT_GT(resumed, 50);
  EXPECT_GT(commands, 5000);
}

}  // namespace
}  // namespace palpa::fri
