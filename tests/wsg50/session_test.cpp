// The client session against the emulator (and against scripted fake grippers for the failure
// paths). Real sockets on 127.0.0.1 with OS-chosen ports.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <optional>

#include "drivers/wsg50/session.hpp"
#include "tests/common/run_until.hpp"
#include "tools/sim/wsg50/emulator.hpp"

namespace palpa::wsg50 {
namespace {

using namespace std::chrono_literals;
using ByteVec = std::vector<std::uint8_t>;

using palpa::test::run_until;

void run_for(asio::io_context& io, std::chrono::milliseconds d) {
  const auto deadline = std::chrono::steady_clock::now() + d;
  run_until(
      io, [&] { return std::chrono::steady_clock::now() >= deadline; }, d + 1s);
}

SessionConfig config_for(std::uint16_t port) {
  SessionConfig c;
  c.transport = transport::TcpOptions{"127.0.0.1", port, true};
  c.backoff_initial = 20ms;
  c.backoff_max = 200ms;
  return c;
}

// A completion slot for Done callbacks.
struct Outcome {
  std::optional<GripperResult<void>> result;
  Done done() {
    return [this](GripperResult<void> r) { result.emplace(std::move(r)); };
  }
  bool ready() const { return result.has_value(); }
};

struct ResponseOutcome {
  std::optional<GripperResult<Response>> result;
  ResponseHandler handler() {
    return [this](GripperResult<Response> r) { result.emplace(std::move(r)); };
  }
  bool ready() const { return result.has_value(); }
};

class Wsg50SessionTest : public ::testing::Test {
 protected:
  void start_emulator(sim::Wsg50EmulatorConfig cfg = {}, sim::KinematicFingerConfig model = {}) {
    emulator_ = std::make_unique<sim::Wsg50Emulator>(
        io_, std::move(cfg), std::make_unique<sim::KinematicFingerModel>(model));
    auto started = emulator_->start();
    ASSERT_TRUE(started.ok()) << started.error().message;
  }
  void connect(SessionConfig cfg) {
    session_ = std::make_unique<Session>(io_, std::move(cfg));
    session_->start();
    ASSERT_TRUE(run_until(
        io_, [&] { return session_->connection_state() == ConnectionState::kConnected; }));
    // The first width sample is the answer to enabling its auto-update (§5).
    ASSERT_TRUE(run_until(io_, [&] { return session_->state().width.sequence > 0; }));
  }
  void connect() { connect(config_for(emulator_->tcp_port())); }
  GripperResult<void> wait(Outcome& o) {
    EXPECT_TRUE(run_until(io_, [&] { return o.ready(); }));
    return o.result.value_or(
        fail(GripperError{GripperError::Kind::kTimeout, {}, {}, "test hang guard"}));
  }
  // Waits until a width sample newer than now has arrived.
  double fresh_width() {
    const auto seq = session_->state().width.sequence;
    EXPECT_TRUE(run_until(io_, [&] { return session_->state().width.sequence > seq + 1; }));
    return session_->state().width.value;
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

TEST_F(Wsg50SessionTest, HomingReferencesTheGripperAndOpensIt) {
  start_emulator();
  connect();
  Outcome before;
  session_->move(0.05, 0.1, before.done());
  auto r = wait(before);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, GripperError::Kind::kStatus);
  EXPECT_EQ(r.error().status, StatusCode::kNotInitialized);
  EXPECT_EQ(r.error().command, CommandId::kMove);

  Outcome homing;
  session_->homing(homing.done());
  auto h = wait(homing);
  ASSERT_TRUE(h.ok()) << h.error().describe();
  EXPECT_TRUE(emulator_->system_state().referenced());
  EXPECT_NEAR(fresh_width(), 0.110, 1e-6);
  ASSERT_TRUE(run_until(
      io_, [&] { return session_->state().system && session_->state().system->referenced(); }));
}

TEST_F(Wsg50SessionTest, PositionStepsReachTheirTargets) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.start_referenced = true;
  start_emulator(cfg);
  connect();
  for (const double target : {0.080, 0.020, 0.0605, 0.100}) {
    Outcome step;
    session_->move(target, 0.2, step.done());
    auto r = wait(step);
    ASSERT_TRUE(r.ok()) << r.error().describe();
    EXPECT_NEAR(fresh_width(), target, 1e-6) << target;
    EXPECT_NEAR(session_->state().speed.value, 0.0, 1e-9);
  }
}

TEST_F(Wsg50SessionTest, GraspStopsAtTheForceLimitAndHolds) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.start_referenced = true;
  sim::KinematicFingerConfig model;
  model.initial_width = 0.080;
  model.part_width = 0.040;
  model.part_stiffness = 20000.0;
  start_emulator(cfg, model);
  connect();
  Outcome grasp;
  session_->grasp(0.040, 0.05, 30.0, grasp.done());
  auto r = wait(grasp);
  ASSERT_TRUE(r.ok()) << r.error().describe();
  EXPECT_DOUBLE_EQ(emulator_->force_limit(), 30.0);
  fresh_width();
  EXPECT_NEAR(session_->state().force.value, 30.0, 1e-3);
  EXPECT_NEAR(session_->state().width.value, 0.040 - 30.0 / 20000.0, 1e-6);

  ResponseOutcome gs;
  session_->request(req::GetGraspingState{}, gs.handler());
  ASSERT_TRUE(run_until(io_, [&] { return gs.ready(); }));
  ASSERT_TRUE(gs.result->ok());
  EXPECT_EQ(std::get<GraspingState>(gs.result->value().data), GraspingState::kHolding);

  Outcome release;
  session_->release(0.070, 0.1, release.done());
  ASSERT_TRUE(wait(release).ok());
  EXPECT_NEAR(fresh_width(), 0.070, 1e-6);
  EXPECT_NEAR(session_->state().force.value, 0.0, 1e-9);
}

TEST_F(Wsg50SessionTest, GraspWithoutAPartFailsWithTheGrippersStatus) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.start_referenced = true;
  start_emulator(cfg);
  connect();
  Outcome grasp;
  session_->grasp(0.030, 0.2, std::nullopt, grasp.done());
  auto r = wait(grasp);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, GripperError::Kind::kStatus);
  EXPECT_EQ(r.error().status, StatusCode::kCmdFailed);
  EXPECT_EQ(r.error().command, CommandId::kGrasp);
  EXPECT_EQ(r.error().describe(), "grasp (0x25): E_CMD_FAILED");
}

TEST_F(Wsg50SessionTest, StopAbortsAMotion) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.start_referenced = true;
  start_emulator(cfg);
  connect();
  Outcome move;
  session_->move(0.0, 0.005, move.done());  // 11 s at 5 mm/s
  ASSERT_TRUE(run_until(io_, [&] { return session_->state().speed.value < -0.004; }));
  Outcome stop;
  session_->stop(stop.done());
  ASSERT_TRUE(wait(stop).ok());
  auto m = wait(move);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().status, StatusCode::kCmdAborted);
}

TEST_F(Wsg50SessionTest, AutoUpdateAt100HzFor10sLosesAndReordersNothing) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.start_referenced = true;
  sim::KinematicFingerConfig model;
  model.initial_width = 0.0;
  start_emulator(cfg, model);
  // Every 0x43 update the emulator sends before it answers the disconnect announcement.
  std::vector<float> sent;
  bool announced = false;
  StreamParser tap_parser;
  emulator_->set_tap([&](transport::Direction d, std::span<const std::uint8_t> bytes,
                         transport::Clock::time_point) {
    if (d != transport::Direction::kSent || announced) {
      return;
    }
    tap_parser.feed(bytes);
    while (auto f = tap_parser.next()) {
      ASSERT_TRUE(f->ok());
      if (f->value().id == 0x07) {
        announced = true;
      } else if (f->value().id == 0x43) {
        auto r = decode_response(f->value());
        ASSERT_TRUE(r.ok());
        sent.push_back(std::get<float>(r->data));
      }
    }
  });
  auto c = config_for(emulator_->tcp_port());
  c.update_period_ms = 10;
  std::vector<std::pair<std::uint64_t, double>> received;
  std::vector<Timestamp> stamps;
  session_ = std::make_unique<Session>(io_, c);
  session_->on_state([&](const GripperState& s, StateChange change) {
    if (change == StateChange::kWidth) {
      received.emplace_back(s.width.sequence, s.width.value);
      stamps.push_back(s.width.received);
    }
  });
  session_->start();
  ASSERT_TRUE(
      run_until(io_, [&] { return session_->connection_state() == ConnectionState::kConnected; }));
  Outcome move;
  session_->move(0.110, 0.011, move.done());  // 10 s of steady motion: every sample differs
  run_for(io_, 10s);
  bool closed = false;
  session_->shutdown([&] { closed = true; });
  ASSERT_TRUE(run_until(io_, [&] { return closed; }));
  session_.reset();

  ASSERT_TRUE(announced);
  ASSERT_GE(sent.size(), 900U);  // 100 Hz for 10 s (plus the first answer)
  ASSERT_EQ(received.size(), sent.size());
  for (std::size_t i = 0; i < received.size(); ++i) {
    ASSERT_EQ(received[i].first, i + 1) << i;
    ASSERT_DOUBLE_EQ(received[i].second, static_cast<double>(sent[i]) * 1e-3) << i;
    if (i > 0) {
      ASSERT_GE(received[i].second, received[i - 1].second) << i;
      ASSERT_GE(stamps[i], stamps[i - 1]) << i;
    }
  }
  EXPECT_FALSE(emulator_->fast_stop());
}

// palpa-sim's gripper runs on the world's time (a SteppedClock moved by the FRI controller's
// ticks): with the clock held, a motion does not progress whatever the wall clock does; moved in 5
// ms ticks, it ends when the simulated time says.
TEST_F(Wsg50SessionTest, EmulatorOnASteppedClockMovesOnlyAsTheClockIsMoved) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.start_referenced = true;
  sim::KinematicFingerConfig model;
  model.initial_width = 0.0;
  auto clock = std::make_shared<sim::SteppedClock>();
  emulator_ = std::make_unique<sim::Wsg50Emulator>(
      io_, cfg, std::make_unique<sim::KinematicFingerModel>(model), clock);
  ASSERT_TRUE(emulator_->start().ok());
  connect();
  Outcome move;
  session_->move(0.010, 0.010, move.done());  // 10 mm at 10 mm/s: about 1 s of simulated time
  run_for(io_, 300ms);
  EXPECT_FALSE(move.ready()) << "the motion went on while the clock was held";
  // Each tick: move the clock, then let both ends exchange what is ready (loopback delivers at
  // once), so that the session sees the end of the motion in the tick it happened.
  for (int tick = 0; tick < 1000 && !move.ready(); ++tick) {
    clock->advance_to(clock->now() + 0.005);
    for (int i = 0; i < 100 && io_.poll() > 0; ++i) {
    }
  }
  ASSERT_TRUE(move.ready());
  ASSERT_TRUE(move.result->ok());
  EXPECT_GT(clock->now(), 0.95);
  EXPECT_LT(clock->now(), 1.2);
}

TEST_F(Wsg50SessionTest, EmulatorRunsOnAFasterClock) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.start_referenced = true;
  sim::KinematicFingerConfig model;
  model.initial_width = 0.0;
  // 100 mm at the minimum speed of 5 mm/s: 20 s of simulated time, 0.4 s of real time at ×50.
  emulator_ = std::make_unique<sim::Wsg50Emulator>(
      io_, cfg, std::make_unique<sim::KinematicFingerModel>(model),
      std::make_shared<sim::ScaledSteadyClock>(io_, 50.0));
  ASSERT_TRUE(emulator_->start().ok());
  connect();
  Outcome move;
  session_->move(0.100, 0.001, move.done());
  ASSERT_TRUE(run_until(
      io_, [&] { return move.ready(); }, 10s))
      << "the emulator ignored its clock's scale";
  ASSERT_TRUE(move.result->ok());
  EXPECT_NEAR(fresh_width(), 0.100, 1e-6);
}

TEST_F(Wsg50SessionTest, ReconnectsAfterTheEmulatorRestarts) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.start_referenced = true;
  start_emulator(cfg);
  connect();
  const std::uint16_t port = emulator_->tcp_port();
  std::vector<ConnectionState> transitions;
  session_->on_state([&](const GripperState& s, StateChange change) {
    if (change == StateChange::kConnection) {
      transitions.push_back(s.connection);
    }
  });
  emulator_.reset();  // switched off
  ASSERT_TRUE(
      run_until(io_, [&] { return session_->connection_state() == ConnectionState::kFaulted; }));
  run_for(io_, 300ms);  // a few refused attempts with backoff
  cfg.tcp_port = port;
  start_emulator(cfg);
  ASSERT_TRUE(
      run_until(io_, [&] { return session_->connection_state() == ConnectionState::kConnected; }));
  EXPECT_EQ(session_->state().connects, 2U);
  ASSERT_GE(transitions.size(), 3U);
  EXPECT_EQ(transitions.front(), ConnectionState::kFaulted);
  EXPECT_EQ(transitions.back(), ConnectionState::kConnected);
  session_->on_state({});  // `transitions` ends with this scope
  Outcome move;
  session_->move(0.03, 0.2, move.done());
  ASSERT_TRUE(wait(move).ok());
  EXPECT_NEAR(fresh_width(), 0.03, 1e-6);
}

TEST_F(Wsg50SessionTest, DropWithoutAnnouncementMeansFastStopUntilAcknowledged) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.start_referenced = true;
  start_emulator(cfg);
  {
    asio::ip::tcp::socket raw(io_);
    raw.connect({asio::ip::make_address("127.0.0.1"), emulator_->tcp_port()});
    ASSERT_TRUE(run_until(io_, [&] { return emulator_->connection_count() == 1; }));
  }  // closed without 0x07
  ASSERT_TRUE(run_until(io_, [&] { return emulator_->fast_stop(); }));
  connect();
  ASSERT_TRUE(run_until(io_, [&] { return session_->state().fast_stop; }));
  Outcome denied;
  session_->move(0.02, 0.1, denied.done());
  auto d = wait(denied);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().status, StatusCode::kAccessDenied);
  EXPECT_TRUE(emulator_->fast_stop());  // the session never acknowledges on its own

  Outcome ack;
  session_->acknowledge_fast_stop(ack.done());
  ASSERT_TRUE(wait(ack).ok());
  EXPECT_FALSE(emulator_->fast_stop());
  ASSERT_TRUE(run_until(io_, [&] { return !session_->state().fast_stop; }));
  Outcome move;
  session_->move(0.02, 0.1, move.done());
  ASSERT_TRUE(wait(move).ok());

  // A clean shutdown announces itself: no FAST STOP afterwards.
  bool closed = false;
  session_->shutdown([&] { closed = true; });
  ASSERT_TRUE(run_until(io_, [&] { return closed && emulator_->connection_count() == 0; }));
  session_.reset();
  EXPECT_FALSE(emulator_->fast_stop());
}

TEST_F(Wsg50SessionTest, ScriptResponsesDeliverFingertipFrames) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.start_referenced = true;
  cfg.script = sim::ScriptLayout::kTactile;
  cfg.tactile = [counter = std::make_shared<std::uint8_t>(0)] {
    std::array<std::uint8_t, kTactileFrameSize> f{};
    for (std::size_t i = 0; i < f.size(); ++i) {
      f[i] = static_cast<std::uint8_t>(*counter + i);
    }
    ++*counter;
    return f;
  };
  start_emulator(cfg);
  auto c = config_for(emulator_->tcp_port());
  c.script_poll_period_ms = 5;
  c.tactile_finger = 1;
  std::vector<std::pair<int, ByteVec>> frames;
  session_ = std::make_unique<Session>(io_, c);
  session_->on_tactile(
      [&](int finger, std::span<const std::uint8_t, kTactileFrameSize> f, Timestamp) {
        frames.emplace_back(finger, ByteVec(f.begin(), f.end()));
      });
  session_->start();
  ASSERT_TRUE(run_until(io_, [&] { return frames.size() >= 5; }));
  session_->on_tactile({});  // `frames` ends with this scope
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].first, 1);
    ASSERT_EQ(frames[k].second.size(), 50U);
    for (std::size_t i = 0; i < 50; ++i) {
      ASSERT_EQ(frames[k].second[i], static_cast<std::uint8_t>(k + i));
    }
  }
}

TEST_F(Wsg50SessionTest, ScriptCommandsWithoutAScriptAreUnknown) {
  start_emulator();
  connect();
  ResponseOutcome out;
  session_->script(req::ScriptRead{}, out.handler());
  ASSERT_TRUE(run_until(io_, [&] { return out.ready(); }));
  ASSERT_FALSE(out.result->ok());
  EXPECT_EQ(out.result->error().status, StatusCode::kCmdUnknown);
  EXPECT_EQ(session_->connection_state(), ConnectionState::kConnected);
}

TEST_F(Wsg50SessionTest, WorksOverUdp) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.udp = true;
  start_emulator(cfg);
  SessionConfig c = config_for(0);
  c.transport = transport::UdpOptions{"127.0.0.1", emulator_->udp_port(), "127.0.0.1", 0};
  connect(c);
  Outcome homing;
  session_->homing(homing.done());
  ASSERT_TRUE(wait(homing).ok());
  EXPECT_NEAR(fresh_width(), 0.110, 1e-6);
  EXPECT_EQ(emulator_->connection_count(), 0U);  // no TCP client
}

TEST_F(Wsg50SessionTest, RefusesToSteerTheAutoUpdatesItOwns) {
  start_emulator();
  connect();
  ResponseOutcome out;
  session_->request(req::GetOpeningWidth{}, out.handler());
  ASSERT_TRUE(run_until(io_, [&] { return out.ready(); }));
  ASSERT_FALSE(out.result->ok());
  EXPECT_EQ(out.result->error().kind, GripperError::Kind::kInvalidArgument);
  Outcome bad;
  session_->move(std::nan(""), 0.1, bad.done());
  auto b = wait(bad);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().kind, GripperError::Kind::kInvalidArgument);
}

TEST(Wsg50SessionOffline, RequestsFailWhenNotConnected) {
  asio::io_context io;
  Session s(io, config_for(1));
  Outcome o;
  s.homing(o.done());
  ASSERT_TRUE(run_until(io, [&] { return o.ready(); }));
  ASSERT_FALSE(o.result->ok());
  EXPECT_EQ(o.result->error().kind, GripperError::Kind::kNotConnected);
}

// A fake gripper: accepts one connection, records what it receives, answers with `reply`.
class FakeGripper {
 public:
  using Reply = std::function<std::optional<ByteVec>(const Frame&)>;
  FakeGripper(asio::io_context& io, Reply reply)
      : acceptor_(io, {asio::ip::make_address("127.0.0.1"), 0}),
        socket_(io),
        reply_(std::move(reply)) {
    acceptor_.async_accept(socket_, [this](error_code ec) {
      if (!ec) {
        read();
      }
    });
  }
  std::uint16_t port() const { return acceptor_.local_endpoint().port(); }
  const std::vector<Frame>& received() const { return received_; }
  bool saw(std::uint8_t id) const {
    return std::any_of(received_.begin(), received_.end(),
                       [&](const Frame& f) { return f.id == id; });
  }
  const ByteVec& raw() const { return raw_; }

 private:
  void read() {
    socket_.async_read_some(asio::buffer(buf_), [this](error_code ec, std::size_t n) {
      if (ec) {
        return;
      }
      raw_.insert(raw_.end(), buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(n));
      parser_.feed(std::span(buf_).first(n));
      while (auto f = parser_.next()) {
        if (!f->ok()) {
          continue;
        }
        received_.push_back(f->value());
        if (auto out = reply_(f->value())) {
          asio::write(socket_, asio::buffer(*out));
        }
      }
      read();
    });
  }
  asio::ip::tcp::acceptor acceptor_;
  asio::ip::tcp::socket socket_;
  Reply reply_;
  std::array<std::uint8_t, 1024> buf_{};
  StreamParser parser_;
  std::vector<Frame> received_;
  ByteVec raw_;
};

SessionConfig quiet_config(std::uint16_t port) {
  auto c = config_for(port);
  c.update_period_ms = 0;
  c.state_period_ms = 0;
  c.request_timeout = 200ms;
  c.motion_timeout = 300ms;
  c.reconnect = false;
  return c;
}

const ByteVec kStopFrame = {0xAA, 0xAA, 0xAA, 0x22, 0x00, 0x00, 0x0E, 0x76};

bool contains(const ByteVec& hay, const ByteVec& needle) {
  return std::search(hay.begin(), hay.end(), needle.begin(), needle.end()) != hay.end();
}

TEST(Wsg50SessionFaults, ATimedOutMotionSendsStopAndFaults) {
  asio::io_context io;
  FakeGripper fake(io, [](const Frame& f) -> std::optional<ByteVec> {
    if (f.id == 0x20) {
      return encode_response(
          Response{CommandId::kHoming, StatusCode::kCmdPending, {}});  // then silence
    }
    return std::nullopt;
  });
  Session s(io, quiet_config(fake.port()));
  s.start();
  ASSERT_TRUE(run_until(io, [&] { return s.connection_state() == ConnectionState::kConnected; }));
  Outcome o;
  s.homing(o.done());
  ASSERT_TRUE(run_until(io, [&] { return o.ready(); }));
  ASSERT_FALSE(o.result->ok());
  EXPECT_EQ(o.result->error().kind, GripperError::Kind::kTimeout);
  EXPECT_EQ(o.result->error().command, CommandId::kHoming);
  EXPECT_EQ(s.connection_state(), ConnectionState::kFaulted);
  ASSERT_TRUE(run_until(io, [&] { return fake.saw(0x22); }));
  EXPECT_TRUE(contains(fake.raw(), kStopFrame));
  EXPECT_NE(s.state().last_fault.find("no final answer"), std::string::npos)
      << s.state().last_fault;
}

TEST(Wsg50SessionFaults, ANonsensicalReplySendsStopAndFaults) {
  asio::io_context io;
  FakeGripper fake(io, [](const Frame& f) -> std::optional<ByteVec> {
    if (f.id == 0x21) {
      return encode_frame(0x21,
                          ByteVec{0x00, 0x00, 0x01});  // success with data on a status-only command
    }
    return std::nullopt;
  });
  Session s(io, quiet_config(fake.port()));
  s.start();
  ASSERT_TRUE(run_until(io, [&] { return s.connection_state() == ConnectionState::kConnected; }));
  Outcome o;
  s.move(0.05, 0.05, o.done());
  ASSERT_TRUE(run_until(io, [&] { return o.ready(); }));
  ASSERT_FALSE(o.result->ok());
  EXPECT_EQ(o.result->error().kind, GripperError::Kind::kProtocol);
  EXPECT_EQ(s.connection_state(), ConnectionState::kFaulted);
  ASSERT_TRUE(run_until(io, [&] { return fake.saw(0x22); }));
}

TEST(Wsg50SessionFaults, PendingOnAGetCommandIsNonsense) {
  asio::io_context io;
  FakeGripper fake(io, [](const Frame& f) -> std::optional<ByteVec> {
    return encode_response(Response{static_cast<CommandId>(f.id), StatusCode::kCmdPending, {}});
  });
  Session s(io, quiet_config(fake.port()));
  s.start();
  ASSERT_TRUE(run_until(io, [&] { return s.connection_state() == ConnectionState::kConnected; }));
  ResponseOutcome o;
  s.request(req::GetTemperature{}, o.handler());
  ASSERT_TRUE(run_until(io, [&] { return o.ready(); }));
  ASSERT_FALSE(o.result->ok());
  EXPECT_EQ(o.result->error().kind, GripperError::Kind::kProtocol);
  ASSERT_TRUE(run_until(io, [&] { return fake.saw(0x22); }));
}

TEST(Wsg50SessionFaults, ARequestWithABadCrcAnswerFailsAndStops) {
  asio::io_context io;
  FakeGripper fake(io, [](const Frame& f) -> std::optional<ByteVec> {
    if (f.id != 0x25) {
      return std::nullopt;
    }
    auto bytes = encode_response(Response{CommandId::kGrasp, StatusCode::kCmdPending, {}});
    bytes.back() ^= 0xFF;
    return bytes;
  });
  Session s(io, quiet_config(fake.port()));
  s.start();
  ASSERT_TRUE(run_until(io, [&] { return s.connection_state() == ConnectionState::kConnected; }));
  Outcome o;
  s.grasp(0.02, 0.05, std::nullopt, o.done());
  ASSERT_TRUE(run_until(io, [&] { return o.ready(); }));
  ASSERT_FALSE(o.result->ok());
  EXPECT_EQ(o.result->error().kind, GripperError::Kind::kProtocol);
  ASSERT_TRUE(run_until(io, [&] { return fake.saw(0x22); }));
}

TEST(Wsg50SessionFaults, BackoffIsBoundedWhileNothingListens) {
  asio::io_context io;
  std::uint16_t port = 0;
  {
    asio::ip::tcp::acceptor probe(io, {asio::ip::make_address("127.0.0.1"), 0});
    port = probe.local_endpoint().port();
  }  // closed again: connections to it are refused
  auto c = quiet_config(port);
  c.reconnect = true;
  c.backoff_initial = 10ms;
  c.backoff_max = 40ms;
  int attempts = 0;
  Session s(io, c);
  s.on_state([&](const GripperState& st, StateChange ch) {
    if (ch == StateChange::kConnection && st.connection == ConnectionState::kConnecting) {
      ++attempts;
    }
  });
  s.start();
  ASSERT_TRUE(run_until(io, [&] { return attempts >= 6; }));
  EXPECT_EQ(s.state().connects, 0U);
  EXPECT_NE(s.state().last_fault.find("connect"), std::string::npos);
}

}  // namespace
}  // namespace palpa::wsg50
