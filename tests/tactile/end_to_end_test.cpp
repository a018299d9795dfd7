// Emulator and lock-step sessions end to end (issue 5): two fingers on one io_context, finger 1
// over a pseudo-terminal with the linear calibration, finger 2 over TCP with the network
// calibration, 500 frames/s each for 10 s: no frame lost, every wrench within quantisation of the
// emulator's input. The only long test of the tactile suite.
#include "drivers/tactile/lockstep_session.hpp"
#include "tests/tactile/sim_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

namespace {

using namespace tactile_test;

tt::FingerOptions named(const char* name) {
  tt::FingerOptions o;
  o.name = name;
  return o;
}

struct SimFinger {
  std::shared_ptr<st::FingerEmulator> emulator;
  std::vector<tt::Wrench> inputs{tt::Wrench::Zero()};  // inputs[n] = true wrench of frame n
  bool armed = false;
  std::size_t first = 0;  // the frame the motion starts at
};

// Zero until the session's bias window (10 + 100 frames) is surely over, then a smooth wrench of
// catalog-like size, slow enough for the logic filter (≪ 0.05 V per frame). It advances per frame
// served, not with the clock: a stall of a loaded machine (a pty exchange took 576 ms under a
// parallel build) then never makes two consecutive frames jump apart, which the filter would
// rightly drop as glitches.
std::shared_ptr<st::WrenchSource> scripted(SimFinger& f) {
  return std::make_shared<st::FunctionWrenchSource>([&f](double) {
    if (!f.armed) {
      return tt::Wrench::Zero().eval();
    }
    // 0.1 Hz at the nominal 500 frames/s.
    const double cycles = 0.1 * static_cast<double>(f.inputs.size() - f.first) / 500.0;
    const double s = (1.0 - std::cos(2.0 * M_PI * cycles)) / 2.0;
    tt::Wrench w;
    w << 2.0 * s, -1.5 * s, -8.0 * s, 0.1 * s, -0.1 * s, 0.02 * s;
    return w;
  });
}

TEST(TactileEndToEnd, PtyAndTcpAt500HzFor10sLoseNoFrame) {
  palpa::asio::io_context io;
  auto clock = std::make_shared<st::RealTimeClock>();
  SimFinger sim[2];
  const char* names[2] = {"sim1/K_sim1.txt", "sim2/K_sim2.txt"};
  for (int i = 0; i < 2; ++i) {
    auto model = st::FingerModel::from_file(finger_file(names[i]), st::SensorEffects::none(),
                                            static_cast<std::uint64_t>(i) + 1);
    ASSERT_TRUE(model.ok()) << model.error().message;
    st::EmulatorOptions options;
    options.name = i == 0 ? "sim1" : "sim2";
    options.pty = i == 0;
    options.tcp = i == 1;
    auto emulator =
        st::FingerEmulator::create(io, std::move(model).value(), scripted(sim[i]), clock, options);
    ASSERT_TRUE(emulator.ok()) << emulator.error().message;
    sim[i].emulator = *emulator;
    SimFinger* f = &sim[i];
    f->emulator->on_frame([f](std::uint64_t n, const tt::Wrench& w, const tt::Counts&) {
      EXPECT_EQ(n, f->inputs.size());
      f->inputs.push_back(w);
      if (n == 150) {
        f->armed = true;
        f->first = f->inputs.size();
      }
    });
  }

  auto lin = tt::load_calibration(finger_file("sim1/K_sim1.txt"));
  auto net = tt::load_calibration(finger_file("sim2/NET_FILE.txt"));
  ASSERT_TRUE(lin.ok() && net.ok());
  std::shared_ptr<tt::TactileFinger> fingers[2] = {
      tt::TactileFinger::create(io, std::move(lin).value(), named("finger1")),
      tt::TactileFinger::create(io, std::move(net).value(), named("finger2"))};
  const tt::Wrench bound[2] = {quantisation_bound(load_matrix(finger_file("sim1/K_sim1.txt"))),
                               quantisation_bound(load_matrix(finger_file("sim2/K_sim2.txt")))};

  tt::Wrench worst[2] = {tt::Wrench::Zero(), tt::Wrench::Zero()};
  std::uint64_t checked[2] = {0, 0};
  for (int i = 0; i < 2; ++i) {
    fingers[i]->on_sample([&, i](const tt::FingerSample& s) {
      ASSERT_LT(s.seq, sim[i].inputs.size());
      const tt::Wrench err = (s.wrench - sim[i].inputs[s.seq]).cwiseAbs();
      worst[i] = worst[i].cwiseMax(err);
      ++checked[i];
    });
  }

  tt::LockstepOptions options;  // 500 Hz, handshake on open
  // Generous: this test is about losing nothing; deadlines and recovery are tested elsewhere
  // (session_test). On a loaded machine a pty exchange can take far longer than the 20 ms default:
  // every write to a pty is handed on by a kernel worker thread (tty_flip_buffer_push queues work),
  // which runs at the normal policy behind whatever else the machine runs; the 500 ms deadline this
  // test had timed out under parallel builds. A timed-out request is flushed, and its frame is
  // lost. The slowest pty exchange is printed.
  options.frame_deadline = std::chrono::seconds(5);
  options.handshake_deadline = std::chrono::seconds(5);
  auto serial = std::make_unique<tt::SerialFingerLink>(
      io, palpa::transport::SerialLineOptions{sim[0].emulator->pty_path(), 1'000'000, 1, true});
  auto tcp = std::make_unique<tt::TcpFingerLink>(io, "127.0.0.1", sim[1].emulator->tcp_port());
  std::shared_ptr<tt::LockstepSession> sessions[2] = {
      tt::LockstepSession::create(io, fingers[0], std::move(serial), options),
      tt::LockstepSession::create(io, fingers[1], std::move(tcp), options)};

  std::uint64_t tap_in = 0, tap_out = 0;
  tt::Clock::time_point requested{};
  std::uint64_t frame_bytes = 0;
  tt::Clock::duration slowest{};
  sessions[0]->set_tap([&](tt::TapDirection d, std::span<const std::uint8_t> bytes,
                           tt::Clock::time_point at) {
    (d == tt::TapDirection::kToFinger ? tap_out : tap_in) += bytes.size();
    if (d == tt::TapDirection::kToFinger && bytes.size() == 1 && bytes[0] == tt::kRequestFrame) {
      requested = at;
      frame_bytes = 0;
    } else if (d == tt::TapDirection::kFromFinger &&
               (frame_bytes += bytes.size()) == tt::kFrameSize) {
      slowest = std::max(slowest, at - requested);
    }
  });

  const auto start = std::chrono::steady_clock::now();
  for (auto& s : sessions) {
    s->start();
  }
  const bool done = run_until(
      io, [&] { return fingers[0]->stats().frames >= 5000 && fingers[1]->stats().frames >= 5000; },
      std::chrono::seconds(60));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (auto& s : sessions) {
    s->stop();
  }
  for (auto& s : sim) {
    s.emulator->close();
  }
  io.poll();
  ASSERT_TRUE(done) << "finger1 " << fingers[0]->stats().frames << " frames, finger2 "
                    << fingers[1]->stats().frames << " frames; " << sessions[0]->last_error()
                    << " / " << sessions[1]->last_error();

  for (int i = 0; i < 2; ++i) {
    const tt::FingerStats& st = fingers[i]->stats();
    std::printf(
        "finger%d: %llu frames in %.2f s (%.1f /s, last window %.1f /s), worst error "
        "[%.4g %.4g %.4g %.4g %.4g %.4g], bound [%.4g %.4g %.4g %.4g %.4g %.4g]\n",
        i + 1, static_cast<unsigned long long>(st.frames), seconds,
        static_cast<double>(st.frames) / seconds, st.rate, worst[i](0), worst[i](1), worst[i](2),
        worst[i](3), worst[i](4), worst[i](5), bound[i](0), bound[i](1), bound[i](2), bound[i](3),
        bound[i](4), bound[i](5));
    EXPECT_EQ(st.timeouts, 0U) << i;
    EXPECT_EQ(st.short_reads, 0U) << i;
    EXPECT_EQ(st.bad_frames, 0U) << i;
    EXPECT_EQ(st.glitches, 0U) << i;
    EXPECT_EQ(st.disconnects, 0U) << i;
    EXPECT_EQ(st.handshakes, 1U) << i;
    // No frame lost: every request but at most the one in flight at stop() was answered, and the
    // session received every frame the emulator served.
    EXPECT_LE(st.requests - st.frames, 1U) << i;
    EXPECT_LE(sim[i].emulator->stats().frames - st.frames, 1U) << i;
    EXPECT_EQ(checked[i], st.frames - 109) << i;  // the 110th frame completes the bias
    EXPECT_EQ(st.wrenches, checked[i]) << i;
    for (int a = 0; a < 6; ++a) {
      EXPECT_LE(worst[i](a), bound[i](a) + 1e-6) << "finger " << i + 1 << " axis " << a;
    }
  }
  std::printf("finger1 (pty): slowest request -> frame %.1f ms\n",
              std::chrono::duration<double, std::milli>(slowest).count());
  // The tap saw every byte of finger 1 both ways: 'z' + one 'a' per request; 'x' + 50 per frame.
  EXPECT_EQ(tap_out, fingers[0]->stats().requests + 1);
  EXPECT_EQ(tap_in, 50 * fingers[0]->stats().frames + 1);
  EXPECT_EQ(tap_in, fingers[0]->stats().bytes_in);
  EXPECT_EQ(tap_out, fingers[0]->stats().bytes_out);
}

}  // namespace
