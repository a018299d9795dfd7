// Fingertip sessions against the emulator: faults, recovery, reconnection, the gripper-port input,
// and the emulator's own protocol (protocols.md §2.3).
#include "drivers/tactile/frame_codec.hpp"
#include "drivers/tactile/lockstep_session.hpp"
#include "tests/tactile/sim_fixture.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/resource.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <thread>
#include <vector>

namespace {

using namespace tactile_test;
using namespace std::chrono_literals;

std::shared_ptr<st::WrenchSource> free_air() {
  return std::make_shared<st::FunctionWrenchSource>(
      [](double) { return tt::Wrench::Zero().eval(); });
}

st::FingerModel sim1_model(st::SensorEffects effects = st::SensorEffects::none()) {
  auto model = st::FingerModel::from_file(finger_file("sim1/K_sim1.txt"), effects, 7);
  EXPECT_TRUE(model.ok());
  return std::move(model).value();
}

std::shared_ptr<tt::TactileFinger> sim1_finger(palpa::asio::io_context& io) {
  auto lin = tt::load_calibration(finger_file("sim1/K_sim1.txt"));
  EXPECT_TRUE(lin.ok());
  tt::FingerOptions options;
  options.name = "finger1";
  options.fault_after = 100ms;
  return tt::TactileFinger::create(io, std::move(lin).value(), options);
}

struct Transport {
  const char* name;
  bool pty;
};

class TactileUnplug : public ::testing::TestWithParam<Transport> {};

// A finger whose emulator is closed becomes a fault (never a zero wrench); restarting it resumes.
TEST_P(TactileUnplug, ClosingGivesAFaultAndRestartingResumes) {
  const bool pty = GetParam().pty;
  palpa::asio::io_context io;
  auto clock = std::make_shared<st::RealTimeClock>();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("palpa_tactile_unplug_" + std::to_string(::getpid()) + GetParam().name);
  std::filesystem::create_directories(dir);
  st::EmulatorOptions eo;
  eo.pty = pty;
  eo.tcp = !pty;
  eo.pty_link = (dir / "finger1").string();
  auto emulator = st::FingerEmulator::create(io, sim1_model(), free_air(), clock, eo);
  ASSERT_TRUE(emulator.ok()) << emulator.error().message;
  eo.tcp_port = (*emulator)->tcp_port();  // a restarted bridge listens on the same port

  auto finger = sim1_finger(io);
  std::unique_ptr<tt::FingerLink> link;
  if (pty) {
    link = std::make_unique<tt::SerialFingerLink>(
        io, palpa::transport::SerialLineOptions{eo.pty_link, 1'000'000, 1, true});
  } else {
    link = std::make_unique<tt::TcpFingerLink>(io, "127.0.0.1", eo.tcp_port);
  }
  tt::LockstepOptions lo;
  lo.reconnect_interval = 50ms;
  auto session = tt::LockstepSession::create(io, finger, std::move(link), lo);
  std::vector<tt::FingerState> states;
  finger->on_state([&](tt::FingerState s, const std::string&) { states.push_back(s); });
  session->start();

  ASSERT_TRUE(run_until(
      io, [&] { return finger->stats().wrenches >= 20; }, 10s))
      << session->last_error();
  ASSERT_TRUE(finger->latest().valid);
  const std::uint64_t seq_before = finger->latest().sample.seq;

  (*emulator)->close();
  emulator->reset();
  const auto unplugged = std::chrono::steady_clock::now();
  ASSERT_TRUE(run_until(
      io, [&] { return finger->state() == tt::FingerState::kFault; }, 5s));
  std::printf(
      "%s: fault reported %.1f ms after the unplug: %s\n", GetParam().name,
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - unplugged)
          .count(),
      finger->fault_reason().c_str());
  EXPECT_FALSE(finger->latest().valid);
  EXPECT_FALSE(finger->fault_reason().empty());
  // At most the answer sent before the unplug and read after it (an answer is collected at the
  // next grid point, LockstepOptions::collect_on_next_request) came in since.
  const std::uint64_t seq_at_fault = finger->latest().sample.seq;
  EXPECT_LE(seq_at_fault, seq_before + 1);
  // It stays a fault while nothing answers, and the last good sample is not replaced.
  (void)run_until(
      io, [] { return false; }, 300ms);
  EXPECT_EQ(finger->state(), tt::FingerState::kFault);
  EXPECT_FALSE(finger->latest().valid);
  EXPECT_EQ(finger->latest().sample.seq, seq_at_fault);

  auto restarted = st::FingerEmulator::create(io, sim1_model(), free_air(), clock, eo);
  ASSERT_TRUE(restarted.ok()) << restarted.error().message;
  const std::uint64_t wrenches = finger->stats().wrenches;
  ASSERT_TRUE(run_until(
      io, [&] { return finger->stats().wrenches >= wrenches + 20; }, 10s))
      << session->last_error();
  EXPECT_TRUE(finger->latest().valid);
  EXPECT_EQ(finger->state(), tt::FingerState::kOk);
  EXPECT_GT(finger->latest().sample.seq, seq_before);
  EXPECT_EQ(finger->stats().connects, 2U);
  EXPECT_EQ(finger->stats().disconnects, 1U);
  EXPECT_LT(finger->latest().sample.wrench.cwiseAbs().maxCoeff(), 0.2);  // free air, re-biased
  // ok → fault → biasing (the re-plugged finger is re-biased) → ok
  ASSERT_GE(states.size(), 4U);
  EXPECT_EQ(states[states.size() - 3], tt::FingerState::kFault);
  EXPECT_EQ(states[states.size() - 2], tt::FingerState::kBiasing);
  EXPECT_EQ(states.back(), tt::FingerState::kOk);

  session->stop();
  (*restarted)->close();
  io.poll();
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Links, TactileUnplug,
                         ::testing::Values(Transport{"pty", true}, Transport{"tcp", false}),
                         [](const auto& p) { return std::string(p.param.name); });

// A session on the tty at `path`, 500 Hz, reading the answers as `collect`, with these deadlines.
std::shared_ptr<tt::LockstepSession> pty_session(palpa::asio::io_context& io,
                                                 std::shared_ptr<tt::TactileFinger> finger,
                                                 const std::string& path, bool collect,
                                                 tt::Clock::duration frame_deadline,
                                                 tt::Clock::duration handshake_deadline = 20ms) {
  tt::LockstepOptions lo;
  lo.frame_deadline = frame_deadline;
  lo.handshake_deadline = handshake_deadline;
  lo.collect_on_next_request = collect;
  return tt::LockstepSession::create(
      io, std::move(finger),
      std::make_unique<tt::SerialFingerLink>(
          io, palpa::transport::SerialLineOptions{path, 1'000'000, 1, true}),
      lo);
}

// Both ways of reading the answer (LockstepOptions::collect_on_next_request).
class TactileReading : public ::testing::TestWithParam<bool> {};
INSTANTIATE_TEST_SUITE_P(Modes, TactileReading, ::testing::Values(true, false),
                         [](const auto& p) { return std::string(p.param ? "collect" : "prompt"); });

// A finger that stays connected but stops answering: timeouts, then a fault; answering again
// resumes without a reconnect.
TEST_P(TactileReading, SilentFingerTimesOutFaultsAndResumes) {
  palpa::asio::io_context io;
  auto clock = std::make_shared<st::RealTimeClock>();
  st::EmulatorOptions eo;
  eo.tcp = false;
  auto emulator = st::FingerEmulator::create(io, sim1_model(), free_air(), clock, eo);
  ASSERT_TRUE(emulator.ok());
  auto finger = sim1_finger(io);
  auto session = pty_session(io, finger, (*emulator)->pty_path(), GetParam(), 10ms);
  session->start();
  ASSERT_TRUE(run_until(
      io, [&] { return finger->stats().wrenches >= 10; }, 10s));

  (*emulator)->set_silent(true);
  ASSERT_TRUE(run_until(
      io, [&] { return finger->state() == tt::FingerState::kFault; }, 5s));
  EXPECT_FALSE(finger->latest().valid);
  EXPECT_GE(finger->stats().timeouts, 1U);
  EXPECT_GE(finger->stats().handshake_failures, 1U);
  EXPECT_EQ(finger->stats().disconnects, 0U);
  EXPECT_NE(finger->fault_reason().find("no frame for"), std::string::npos)
      << finger->fault_reason();

  (*emulator)->set_silent(false);
  const auto wrenches = finger->stats().wrenches;
  ASSERT_TRUE(run_until(
      io, [&] { return finger->stats().wrenches >= wrenches + 10; }, 10s));
  EXPECT_EQ(finger->state(), tt::FingerState::kOk);
  EXPECT_EQ(finger->stats().connects, 1U);
  session->stop();
  (*emulator)->close();
  io.poll();
}

// A device path that does not exist: the fault names it, and the session keeps retrying.
TEST(TactileSession, MissingDeviceIsAFaultThatNamesIt) {
  palpa::asio::io_context io;
  auto finger = sim1_finger(io);
  tt::LockstepOptions lo;
  lo.reconnect_interval = 20ms;
  auto session = tt::LockstepSession::create(
      io, finger,
      std::make_unique<tt::SerialFingerLink>(
          io, palpa::transport::SerialLineOptions{"/dev/palpa-no-finger", 1'000'000, 1, true}),
      lo);
  session->start();
  ASSERT_TRUE(run_until(
      io, [&] { return finger->state() == tt::FingerState::kFault; }, 5s));
  EXPECT_EQ(finger->fault_reason(),
            "finger1: /dev/palpa-no-finger: open: No such file or directory");
  EXPECT_FALSE(finger->latest().valid);
  session->stop();
  io.poll();
}

// A finger played by hand on a pseudo-terminal: 'z' → 'x', and the n-th 'a' → answers[n] (the
// last one repeated); an answer shorter than 50 bytes is one cut short, followed by silence. The
// answer to request `late` sends its first `late_split` bytes at once and the rest `late_by` later.
class HandFinger {
 public:
  explicit HandFinger(palpa::asio::io_context& io) : master_(io), timer_(io) {
    termios raw{};
    ::cfmakeraw(&raw);
    int master = -1;
    if (::openpty(&master, &slave_, nullptr, &raw, nullptr) == 0) {
      path_ = ::ttyname(slave_);
      master_.assign(master);
    }
  }
  ~HandFinger() {
    if (slave_ >= 0) {
      ::close(slave_);
    }
  }
  const std::string& path() const { return path_; }
  std::vector<std::vector<std::uint8_t>> answers;
  std::size_t requests = 0;
  std::size_t late = SIZE_MAX;
  std::size_t late_split = 0;
  std::chrono::milliseconds late_by{0};

  void start() {
    master_.async_read_some(palpa::asio::buffer(in_), [this](palpa::error_code ec, std::size_t n) {
      if (ec) {
        return;
      }
      for (std::size_t i = 0; i < n; ++i) {
        if (in_[i] == tt::kRequestHandshake) {
          send({tt::kHandshakeReply});
        } else if (in_[i] == tt::kRequestFrame && !answers.empty()) {
          const auto& answer = answers[std::min(requests, answers.size() - 1)];
          if (requests == late) {
            send({answer.begin(), answer.begin() + static_cast<std::ptrdiff_t>(late_split)});
            rest_.assign(answer.begin() + static_cast<std::ptrdiff_t>(late_split), answer.end());
            timer_.expires_after(late_by);
            timer_.async_wait([this](palpa::error_code e) {
              if (!e) {
                send(rest_);
              }
            });
          } else {
            send(answer);
          }
          ++requests;
        }
      }
      start();
    });
  }

 private:
  void send(const std::vector<std::uint8_t>& bytes) {
    ASSERT_EQ(::write(master_.native_handle(), bytes.data(), bytes.size()),
              static_cast<ssize_t>(bytes.size()));
  }
  palpa::asio::posix::stream_descriptor master_;
  palpa::asio::steady_timer timer_;
  std::vector<std::uint8_t> rest_;
  int slave_ = -1;
  std::string path_;
  std::array<std::uint8_t, 64> in_{};
};

// An answer cut short is read out and counted as a short read once its deadline has passed (not as
// a timeout, and not as a frame), the session recovers with a handshake and goes on; every byte is
// accounted for.
std::vector<std::uint8_t> hand_frame() {
  std::vector<std::uint8_t> frame(tt::kFrameSize);
  for (std::size_t k = 0; k < tt::kTaxelCount; ++k) {
    frame[2 * k] = static_cast<std::uint8_t>(k);  // count 2048 + k
    frame[2 * k + 1] = 0x08;
  }
  return frame;
}

// Runs a session against `hand` (deadlines `deadline`) until 20 frames are in: the counters.
tt::FingerStats twenty_frames(palpa::asio::io_context& io, HandFinger& hand, bool collect,
                              tt::Clock::duration deadline) {
  hand.start();
  auto finger = sim1_finger(io);
  auto session = pty_session(io, finger, hand.path(), collect, deadline, deadline);
  session->start();
  EXPECT_TRUE(run_until(
      io, [&] { return finger->stats().frames >= 20; }, 30s))
      << session->last_error();
  session->stop();
  io.poll();
  return finger->stats();
}

// An answer that has only begun at the next grid point (20 bytes, the other 30 come 10 ms later,
// before the deadline) is read to its end and taken: no timeout, no short read, no handshake, and
// the requests go on after it. The deadlines are long: a pty exchange can take 100s of ms on a
// loaded machine (end_to_end_test.cpp).
TEST_P(TactileReading, AnswerCompletedAfterTheNextGridPointIsTaken) {
  palpa::asio::io_context io;
  HandFinger hand(io);
  ASSERT_FALSE(hand.path().empty());
  hand.answers.push_back(hand_frame());
  hand.late = 5;
  hand.late_split = 20;
  hand.late_by = 10ms;
  const tt::FingerStats st = twenty_frames(io, hand, GetParam(), 2s);
  EXPECT_EQ(st.short_reads, 0U);
  EXPECT_EQ(st.timeouts, 0U);
  EXPECT_EQ(st.bad_frames, 0U);
  EXPECT_EQ(st.handshakes, 1U);
  EXPECT_EQ(st.bytes_in, 50 * st.frames + st.handshakes);
  EXPECT_LE(st.requests - st.frames, 1U);
}

TEST_P(TactileReading, AnswerCutShortIsCountedAfterItsDeadline) {
  palpa::asio::io_context io;
  HandFinger hand(io);
  ASSERT_FALSE(hand.path().empty());
  const std::vector<std::uint8_t> frame = hand_frame();
  for (int i = 0; i < 5; ++i) {
    hand.answers.push_back(frame);
  }
  hand.answers.emplace_back(frame.begin(), frame.begin() + 30);
  hand.answers.push_back(frame);
  // The deadline is what the short answer waits for; long for the reason given above.
  const tt::FingerStats st = twenty_frames(io, hand, GetParam(), 1s);
  EXPECT_EQ(st.short_reads, 1U);
  EXPECT_EQ(st.timeouts, 0U);
  EXPECT_EQ(st.bad_frames, 0U);
  EXPECT_EQ(st.handshakes, 2U);  // on open and after the short read
  EXPECT_EQ(st.disconnects, 0U);
  EXPECT_EQ(st.bytes_in, 50 * st.frames + 30 + st.handshakes);
  // The short one, and at most one outstanding at the stop (which the finger may not have read).
  EXPECT_LE(st.requests - st.frames, 2U);
  EXPECT_LE(hand.requests, st.requests);
  EXPECT_LE(st.requests - hand.requests, 1U);
}

// A session paced by the FRI cycle (request_on_cycle, daemon/cell/cycle_pacer.hpp) on a hand finger
// answering every request: `options` as given, with long deadlines (a pty exchange can take 100s of
// ms on a loaded machine). Every byte the session writes and reads is stamped in `writes`/`reads`.
struct CyclePaced {
  CyclePaced(palpa::asio::io_context& io, tt::LockstepOptions options) : hand(io) {
    hand.answers.push_back(hand_frame());
    hand.start();
    finger = sim1_finger(io);
    options.frame_deadline = 2s;
    options.handshake_deadline = 2s;
    session = tt::LockstepSession::create(
        io, finger,
        std::make_unique<tt::SerialFingerLink>(
            io, palpa::transport::SerialLineOptions{hand.path(), 1'000'000, 1, true}),
        options);
    session->set_tap([this](tt::TapDirection d, std::span<const std::uint8_t> bytes,
                            tt::Clock::time_point at) {
      if (d == tt::TapDirection::kToFinger && bytes.size() == 1 && bytes[0] == tt::kRequestFrame) {
        writes.push_back(at);
      } else if (d == tt::TapDirection::kFromFinger) {
        reads.push_back(at);
      }
    });
  }
  // One cycle's request, taken as soon as the session can take one (run_until checks after each
  // handler: the first check after the opening handshake takes it, before the grid's first
  // point), then its frame read.
  void cycle(palpa::asio::io_context& io) {
    const std::uint64_t frames = finger->stats().frames;
    ASSERT_TRUE(run_until(
        io, [&] { return session->request_on_cycle(); }, 10s))
        << session->last_error();
    EXPECT_FALSE(session->request_on_cycle());  // its frame is on its way: not asked twice
    ASSERT_TRUE(run_until(
        io, [&] { return finger->stats().frames > frames; }, 10s))
        << session->last_error();
  }
  HandFinger hand;
  std::shared_ptr<tt::TactileFinger> finger;
  std::shared_ptr<tt::LockstepSession> session;
  std::vector<tt::Clock::time_point> writes;
  std::vector<tt::Clock::time_point> reads;
};

// While the cycles come, the session's own grid stands down: with a 10 ms grid and 30 ms between
// cycles, every request the finger sees is one a cycle asked for.
TEST(TactileSession, RequestsOnTheCycleStandTheGridDown) {
  palpa::asio::io_context io;
  tt::LockstepOptions options;
  options.rate = 100.0;
  options.cycle_fallback = 100s;
  CyclePaced paced(io, options);
  ASSERT_FALSE(paced.hand.path().empty());
  paced.session->start();
  for (int n = 0; n < 10; ++n) {
    paced.cycle(io);
    run_until(
        io, [] { return false; }, 30ms);  // between two cycles: three grid points
  }
  const tt::FingerStats st = paced.finger->stats();
  EXPECT_EQ(st.frames, 10U);
  EXPECT_EQ(st.requests, 10U);
  EXPECT_EQ(paced.hand.requests, 10U);
  EXPECT_EQ(paced.writes.size(), 10U);
  EXPECT_EQ(st.timeouts, 0U);
  EXPECT_EQ(st.handshakes, 1U);
  paced.session->stop();
  io.poll();
}

// A grid already running (each answer collected at the next grid point, with the next request)
// hands over to the cycles at the first one: that cycle takes the grid's request on its way as its
// own (nothing sent), and from its frame on every request is one a cycle asked for. Before, the
// grid's request was on its way at every cycle and the cycles took over only after a late frame:
// a lockstep palpa-sim's first run aborted with samples a wall-clock period (16 cycles) apart.
TEST(TactileSession, TheFirstCycleTakesOverFromARunningGrid) {
  palpa::asio::io_context io;
  tt::LockstepOptions options;
  options.rate = 500.0;
  options.cycle_fallback = 100s;
  CyclePaced paced(io, options);
  ASSERT_FALSE(paced.hand.path().empty());
  paced.session->start();
  ASSERT_TRUE(run_until(
      io, [&] { return paced.finger->stats().frames >= 5; }, 10s))
      << paced.session->last_error();
  paced.session->request_on_cycle();  // asks, or takes the grid's request on its way
  const std::size_t before = paced.writes.size();
  for (int n = 0; n < 10; ++n) {
    paced.cycle(io);
    run_until(
        io, [] { return false; }, 10ms);  // between two cycles: five grid points
  }
  EXPECT_EQ(paced.writes.size() - before, 10U);
  EXPECT_EQ(paced.finger->stats().timeouts, 0U);
  paced.session->stop();
  io.poll();
}

// A recovery on the grid (a frame out of step: flush, settle, handshake) is not taken for a frame
// on its way: cycles that come during its settle leave it alone, the handshake follows, and the
// cycles then take over. Adopting there made the settle's timer stale and the session stopped.
TEST(TactileSession, CyclesDuringARecoveryLetItFinish) {
  palpa::asio::io_context io;
  tt::LockstepOptions options;
  options.rate = 500.0;
  options.cycle_fallback = 100s;
  CyclePaced paced(io, options);
  ASSERT_FALSE(paced.hand.path().empty());
  std::vector<std::uint8_t> bad = hand_frame();
  bad[1] |= 0x40;  // out of step (a high byte's top nibble set, protocols.md §2.3)
  paced.hand.answers = {hand_frame(), hand_frame(), bad, hand_frame()};
  paced.session->start();
  ASSERT_TRUE(run_until(
      io, [&] { return paced.finger->stats().bad_frames == 1; }, 10s))
      << paced.session->last_error();
  // A cycle after every handler from the moment the bad frame was seen (the recovery's settle).
  const std::uint64_t frames = paced.finger->stats().frames;
  ASSERT_TRUE(run_until(
      io,
      [&] {
        paced.session->request_on_cycle();
        return paced.finger->stats().frames >= frames + 10;
      },
      10s))
      << "frames " << paced.finger->stats().frames << ", handshakes "
      << paced.finger->stats().handshakes;
  EXPECT_EQ(paced.finger->stats().handshakes, 2U);  // on open and after the bad frame
  paced.session->stop();
  io.poll();
}

// When the cycles stop (no FRI stream), the grid takes over again, no sooner than cycle_fallback
// after the last cycle's frame came in.
TEST(TactileSession, WithoutCyclesTheGridResumesAfterTheFallback) {
  palpa::asio::io_context io;
  tt::LockstepOptions options;
  options.rate = 100.0;
  options.cycle_fallback = 60ms;
  CyclePaced paced(io, options);
  ASSERT_FALSE(paced.hand.path().empty());
  paced.session->start();
  for (int n = 0; n < 3; ++n) {
    paced.cycle(io);
  }
  ASSERT_EQ(paced.writes.size(), 3U);
  ASSERT_FALSE(paced.reads.empty());
  const tt::Clock::time_point last_frame_in = paced.reads.back();
  ASSERT_TRUE(run_until(
      io, [&] { return paced.finger->stats().frames >= 8; }, 10s))
      << paced.session->last_error();
  ASSERT_GE(paced.writes.size(), 4U);
  EXPECT_GE(paced.writes[3] - last_frame_in, options.cycle_fallback);
  EXPECT_EQ(paced.finger->stats().timeouts, 0U);
  paced.session->stop();
  io.poll();
}

// Voluntary context switches of the calling thread: the times it slept and was woken again.
long wakeups_of_this_thread() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return u.ru_nvcsw;
}

// Bytes arriving at a link the reactor watches wake the io_context's thread each time, wanted or
// not; an idle link (LockstepSession collects answers with try_read) does not, and nothing is lost.
TEST(TactileLink, AnIdleSerialLinkDoesNotWakeTheThreadForArrivingBytes) {
  int master = -1, slave = -1;
  termios raw{};
  ::cfmakeraw(&raw);
  ASSERT_EQ(::openpty(&master, &slave, nullptr, &raw, nullptr), 0);
  palpa::asio::io_context io;
  tt::SerialFingerLink link(io, {::ttyname(slave), 1'000'000, 1, false});
  bool opened = false;
  link.async_open([&](const palpa::Status& s) { opened = s.ok(); });
  ASSERT_TRUE(run_until(
      io, [&] { return opened; }, 5s));
  // One asynchronous read: the link is now watched.
  std::array<std::uint8_t, 64> buf{};
  std::size_t got = 0;
  ASSERT_EQ(::write(master, "a", 1), 1);
  link.async_read_some(buf, [&](palpa::error_code, std::size_t n) { got = n; });
  ASSERT_TRUE(run_until(
      io, [&] { return got == 1; }, 5s));

  constexpr int kBytes = 20;
  const auto wakeups_while_bytes_arrive = [&] {
    std::thread writer([master] {
      for (int i = 0; i < kBytes; ++i) {
        std::this_thread::sleep_for(10ms);
        (void)::write(master, "b", 1);
      }
    });
    palpa::asio::steady_timer end(io);
    end.expires_after(10ms * kBytes + 100ms);
    end.async_wait([](palpa::error_code) {});
    io.restart();
    const long before = wakeups_of_this_thread();
    io.run();
    const long wakeups = wakeups_of_this_thread() - before;
    writer.join();
    return wakeups;
  };
  const long watched = wakeups_while_bytes_arrive();
  palpa::error_code ec;
  EXPECT_EQ(link.try_read(buf, ec), static_cast<std::size_t>(kBytes));
  EXPECT_FALSE(ec);

  link.idle();
  const long idle = wakeups_while_bytes_arrive();
  std::printf("wake-ups for %d bytes: watched %ld, idle %ld\n", kBytes, watched, idle);
  EXPECT_GE(watched, kBytes / 4);  // a pty hands bytes on one write at a time
  EXPECT_LE(idle, 3);              // the end timer (and at most a stray one or two)
  EXPECT_EQ(link.try_read(buf, ec), static_cast<std::size_t>(kBytes));
  EXPECT_FALSE(ec);
  EXPECT_EQ(link.try_read(buf, ec), 0U);  // nothing more, and no error: would block
  EXPECT_FALSE(ec);
  link.close();
  ::close(master);
  ::close(slave);
}

// Frames carried in the WSG 50's 0xB0 script response (protocols.md §1.8/§1.9) go straight to
// accept_frame(); the watchdog works the same.
TEST(TactileGripperPort, FramesFromTheScriptResponse) {
  palpa::asio::io_context io;
  auto finger = sim1_finger(io);
  finger->start();
  st::FingerModel model = sim1_model();
  const auto frame_for = [&](const tt::Wrench& w) {
    return *tt::encode_frame(model.ideal_counts_for(w));
  };
  const auto t0 = tt::Clock::now();
  // 10 discarded + 99 averaged: the 110th frame completes the bias and is the first wrench.
  for (int i = 0; i < 109; ++i) {
    finger->accept_frame(frame_for(tt::Wrench::Zero()), t0);
  }
  EXPECT_EQ(finger->state(), tt::FingerState::kBiasing);
  EXPECT_FALSE(finger->latest().valid);

  tt::Wrench w;
  w << 0.5, -0.3, -4.0, 0.02, 0.01, 0.0;
  // Ramped in 20 frames: a step to w at once would be rejected by the logic filter (§2.6).
  auto t1 = t0;
  for (int k = 1; k <= 20; ++k) {
    t1 = t0 + k * 20ms;
    finger->accept_frame(frame_for(w * (k / 20.0)), t1);
  }
  ASSERT_TRUE(finger->latest().valid);
  EXPECT_EQ(finger->stats().glitches, 0U);
  EXPECT_EQ(finger->latest().sample.seq, 129U);
  EXPECT_EQ(finger->latest().sample.stamp, t1);
  const tt::Wrench bound = quantisation_bound(load_matrix(finger_file("sim1/K_sim1.txt")));
  for (int a = 0; a < 6; ++a) {
    EXPECT_LE(std::abs(finger->latest().sample.wrench(a) - w(a)), bound(a)) << a;
  }

  // A frame out of step (high nibble set) and a truncated one are counted and change nothing.
  tt::Frame bad = frame_for(w);
  bad[1] |= 0x40;
  finger->accept_frame(bad, t1 + 20ms);
  finger->accept_frame(std::span<const std::uint8_t>(bad).first(30), t1 + 40ms);
  EXPECT_EQ(finger->stats().bad_frames, 2U);
  EXPECT_EQ(finger->latest().sample.seq, 129U);

  // Nothing more arrives: a fault within fault_after (100 ms) plus one watchdog period.
  ASSERT_TRUE(run_until(
      io, [&] { return finger->state() == tt::FingerState::kFault; }, 5s));
  EXPECT_FALSE(finger->latest().valid);
  finger->stop();
  io.poll();
}

// The emulator answers as the firmware does: 'z' → 'x', 'a' → 50 bytes, other bytes ignored.
TEST(TactileEmulator, AnswersLikeTheFirmwareOnAPty) {
  palpa::asio::io_context io;
  auto clock = std::make_shared<st::ManualClock>();
  tt::Wrench w;
  w << 1.0, 0.0, -5.0, 0.0, 0.05, 0.0;
  auto source = std::make_shared<st::FunctionWrenchSource>([w](double) { return w; });
  st::EmulatorOptions eo;
  eo.tcp = false;
  auto model = sim1_model();
  const tt::Counts expected = model.ideal_counts_for(w);
  auto emulator = st::FingerEmulator::create(io, std::move(model), source, clock, eo);
  ASSERT_TRUE(emulator.ok());
  auto line =
      palpa::transport::open_serial_line(io, {(*emulator)->pty_path(), 1'000'000, 1, false});
  ASSERT_TRUE(line.ok()) << line.error().message;
  const std::array<std::uint8_t, 3> request{'z', 'q', 'a'};
  std::array<std::uint8_t, 51> reply{};
  bool read_done = false;
  palpa::asio::async_write(line->stream, palpa::asio::buffer(request),
                           [](palpa::error_code, std::size_t) {});
  palpa::asio::async_read(line->stream, palpa::asio::buffer(reply),
                          [&](palpa::error_code ec, std::size_t) { read_done = !ec; });
  ASSERT_TRUE(run_until(
      io, [&] { return read_done; }, 5s));
  EXPECT_EQ(reply[0], 'x');
  auto counts = tt::decode_frame(std::span<const std::uint8_t>(reply).subspan(1));
  ASSERT_TRUE(counts.ok());
  EXPECT_EQ(*counts, expected);  // no noise configured: exactly the ideal counts
  EXPECT_EQ((*emulator)->stats().handshakes, 1U);
  EXPECT_EQ((*emulator)->stats().frames, 1U);
  EXPECT_EQ((*emulator)->stats().ignored, 1U);
  (*emulator)->close();
  io.poll();
}

// The forward model and the shipped calibration are a consistent pair, and the physics.md §2
// effects are there when asked for: an offset, noise of the configured size, crosstalk.
TEST(TactileEmulator, ForwardModelIsConsistentWithTheShippedCalibration) {
  const tt::LinearMatrix c = load_matrix(finger_file("sim1/K_sim1.txt"));
  st::FingerModel model = sim1_model();
  const tt::Wrench bound = quantisation_bound(c);
  tt::Volts rest;
  tt::counts_to_volts(model.ideal_counts_for(tt::Wrench::Zero()), rest);
  for (int trial = 0; trial < 50; ++trial) {
    // Inside the simulated finger's range (no taxel at 0 or 4095 counts).
    tt::Wrench w = tt::Wrench::Random();
    w.head<2>() *= 3.0;
    w(2) = -5.0 + 5.0 * w(2);
    w.segment<2>(3) *= 0.1;
    w(5) *= 0.02;
    const tt::Counts counts = model.ideal_counts_for(w);
    for (auto count : counts) {
      ASSERT_GT(count, 0);
      ASSERT_LT(count, tt::kMaxCount);
    }
    tt::Volts v;
    tt::counts_to_volts(counts, v);
    const tt::Wrench back = c * (v - rest);
    for (int a = 0; a < 6; ++a) {
      EXPECT_LE(std::abs(back(a) - w(a)), bound(a)) << trial << " axis " << a;
    }
  }

  st::SensorEffects effects;  // catalog.yaml figures
  effects.drift_force = 0.0;
  st::FingerModel noisy = sim1_model(effects);
  const int n = 4000;
  tt::Wrench sum = tt::Wrench::Zero();
  tt::Wrench sum2 = tt::Wrench::Zero();
  for (int i = 0; i < n; ++i) {
    tt::Volts v;
    tt::counts_to_volts(noisy.counts_for(tt::Wrench::Zero(), 0.002 * i), v);
    const tt::Wrench r = c * (v - noisy.rest_volts());
    sum += r;
    sum2 += r.cwiseProduct(r);
  }
  const tt::Wrench mean = sum / n;
  const tt::Wrench sigma = (sum2 / n - mean.cwiseProduct(mean)).cwiseSqrt();
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(mean(a), noisy.offset()(a), 0.01) << a;
    EXPECT_LE(std::abs(noisy.offset()(a)), effects.bias_force);
    EXPECT_NEAR(sigma(a), effects.noise_force, 0.1 * effects.noise_force + bound(a)) << a;
  }
}

}  // namespace
