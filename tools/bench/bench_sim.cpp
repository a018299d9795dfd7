// How fast palpa-sim's --speed can run with palpad's three kinds of client attached: a plain
// program printing figures (nothing asserted). For each speed X it starts the palpa-sim executable
// and, on one io_context thread as palpad does, runs
//   - the FRI client answering every monitoring message (a slow sine on joint 1 once commanding),
//   - both fingertips polled lock-step over TCP at 500·X requests per wall second (the world's
//     500 frames per world second),
//   - the WSG 50 session with its auto-updates (10 ms of world time each),
// for a few wall seconds, and reports whether the controller stayed in COMMANDING_ACTIVE with
// quality GOOD or better, and the rates each party reached.
//
//   bench_sim [--sim PATH] [--seconds S] [X ...]     (default X: 1 2 5 10 20 50)
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/fri/client_session.hpp"
#include "drivers/tactile/calibration.hpp"
#include "drivers/tactile/finger.hpp"
#include "drivers/tactile/link.hpp"
#include "drivers/tactile/lockstep_session.hpp"
#include "drivers/wsg50/session.hpp"
#include "palpa/asio.hpp"
#include "tools/sim/sim_process.hpp"

#ifndef PALPA_BINARY_DIR
#define PALPA_BINARY_DIR "."
#endif
#ifndef PALPA_SOURCE_DIR
#define PALPA_SOURCE_DIR "."
#endif

namespace {

namespace fs = std::filesystem;
using namespace palpa;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

struct Hook final : fri::ExplorerHook {
  std::uint64_t messages = 0;
  std::uint64_t active_messages = 0;
  std::uint64_t left_active = 0;  // COMMANDING_ACTIVE → anything else
  std::uint64_t below_good = 0;   // messages with quality < GOOD after the first ACTIVE
  bool active = false;
  bool was_active = false;
  fri::JointArray start{};
  std::uint64_t k = 0;

  std::optional<fri::JointArray> on_cycle(const fri::RobotState& s) noexcept override {
    ++messages;
    const bool now_active = s.session_state == fri::SessionState::kCommandingActive;
    if (was_active && !now_active) {
      ++left_active;
    }
    if (was_active && s.quality < fri::Quality::kGood) {
      ++below_good;
    }
    was_active = was_active || now_active;
    if (!now_active || !s.message.measured_joint_position) {
      active = false;
      return std::nullopt;
    }
    if (!active) {
      active = true;
      start = *s.message.measured_joint_position;
      k = 0;
    }
    ++active_messages;
    fri::JointArray q = start;
    // 0.05 rad, 0.2 Hz of world time: far below the guard's 0.5 rad/s.
    q[0] +=
        0.05 * std::sin(2.0 * std::numbers::pi * 0.2 * s.sample_time * static_cast<double>(k++));
    return q;
  }
};

double cpu_seconds_of(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  if (close == std::string::npos) {
    return 0.0;
  }
  std::istringstream rest(text.substr(close + 2));
  std::string field;
  double utime = 0.0;
  double stime = 0.0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) {
      utime = std::stod(field);
    }
    if (i == 15) {
      stime = std::stod(field);
    }
  }
  return (utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

double own_cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void run_speed(const std::string& sim_binary, double speed, double seconds) {
  const fs::path dir =
      fs::temp_directory_path() / ("palpa-bench-sim-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  sim::SimProcess sim(
      sim_binary, {"--catalog", std::string(PALPA_SOURCE_DIR) + "/config/catalog.yaml", "--object",
                   "denkmit_m", "--speed", std::to_string(speed), "--runtime-dir", dir.string()});
  if (!sim.wait_ready(20s)) {
    std::cout << "speed " << speed << ": palpa-sim did not start: " << sim.err() << "\n";
    return;
  }
  const auto e = sim::SimProcess::read_json((dir / "endpoints.json").string());
  const int pid = e["pid"].get<int>();
  asio::io_context io;

  Hook hook;
  fri::ClientConfig fc;
  fc.local = {asio::ip::make_address("127.0.0.1"), e["fri"]["port"].get<std::uint16_t>()};
  fc.controller_address = asio::ip::make_address("127.0.0.2");
  fri::ClientSession client(io, fc, hook);
  client.start();

  wsg50::SessionConfig wc;
  wc.transport =
      transport::TcpOptions{"127.0.0.1", e["gripper"]["port"].get<std::uint16_t>(), true};
  wsg50::Session gripper(io, wc);
  std::uint64_t gripper_updates = 0;
  gripper.on_state([&](const wsg50::GripperState&, wsg50::StateChange c) {
    if (c == wsg50::StateChange::kWidth) {
      ++gripper_updates;
    }
  });
  gripper.start();

  std::vector<std::shared_ptr<tactile::TactileFinger>> fingers;
  std::vector<std::shared_ptr<tactile::LockstepSession>> sessions;
  const double finger_rate = 500.0 * speed;
  for (const auto& f : e["fingers"]) {
    const auto format = f["calibration"]["model"] == "linear"
                            ? tactile::CalibrationFormat::kLinear
                            : tactile::CalibrationFormat::kNetwork;
    auto calibration =
        tactile::load_calibration(f["calibration"]["file"].get<std::string>(), format);
    if (!calibration) {
      std::cout << calibration.error().message << "\n";
      return;
    }
    tactile::FingerOptions fo;
    fo.name = f["name"].get<std::string>();
    auto finger = tactile::TactileFinger::create(
        io, std::shared_ptr<const tactile::Calibration>(std::move(*calibration)), fo);
    tactile::LockstepOptions lo;
    lo.rate = finger_rate;
    auto session = tactile::LockstepSession::create(
        io, finger,
        std::make_unique<tactile::TcpFingerLink>(io, "127.0.0.1", f["port"].get<std::uint16_t>()),
        lo);
    session->start();
    fingers.push_back(finger);
    sessions.push_back(session);
  }

  // Until commanding (or 10 s), then the measured window.
  const auto give_up = Clock::now() + 10s;
  while (!hook.active && Clock::now() < give_up) {
    io.run_for(10ms);
  }
  const bool reached = hook.active;
  const std::uint64_t m0 = hook.messages;
  const std::uint64_t f0 = fingers[0]->stats().frames + fingers[1]->stats().frames;
  const std::uint64_t t0 = fingers[0]->stats().timeouts + fingers[1]->stats().timeouts;
  const std::uint64_t g0 = gripper_updates;
  const double sim_cpu0 = cpu_seconds_of(pid);
  const double own_cpu0 = own_cpu_seconds();
  const auto w0 = Clock::now();
  const auto end =
      w0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  while (Clock::now() < end) {
    io.run_for(10ms);
  }
  const double wall = std::chrono::duration<double>(Clock::now() - w0).count();
  const double sim_cpu = cpu_seconds_of(pid) - sim_cpu0;
  const double own_cpu = own_cpu_seconds() - own_cpu0;

  const double fri_expected = wall * speed * 1000.0 / e["fri"]["send_period_ms"].get<double>();
  const double fri_got = static_cast<double>(hook.messages - m0);
  const double frames =
      static_cast<double>(fingers[0]->stats().frames + fingers[1]->stats().frames - f0);
  const auto timeouts = fingers[0]->stats().timeouts + fingers[1]->stats().timeouts - t0;
  const double updates = static_cast<double>(gripper_updates - g0);
  const bool follows = reached && hook.left_active == 0 && hook.below_good == 0 &&
                       fri_got > 0.95 * fri_expected && frames > 0.9 * 2.0 * finger_rate * wall;
  std::printf(
      "speed %6.2f  %-7s commanding %-3s left_active %3llu below_good %5llu | FRI %8.0f/s of "
      "%8.0f/s | fingers "
      "%8.0f/s of %8.0f/s (timeouts %llu) | gripper updates %7.0f/s | cpu sim %3.0f %% clients "
      "%3.0f %%\n",
      speed, follows ? "FOLLOWS" : "behind", reached ? "yes" : "no",
      static_cast<unsigned long long>(hook.left_active),
      static_cast<unsigned long long>(hook.below_good), fri_got / wall, fri_expected / wall,
      frames / wall, 2.0 * finger_rate, static_cast<unsigned long long>(timeouts), updates / wall,
      100.0 * sim_cpu / wall, 100.0 * own_cpu / wall);
  std::fflush(stdout);

  for (auto& s : sessions) {
    s->stop();
  }
  client.stop();
  bool shut = false;
  gripper.shutdown([&] { shut = true; });
  const auto stop_by = Clock::now() + 1s;
  while (!shut && Clock::now() < stop_by) {
    io.run_for(10ms);
  }
  const int rc = sim.terminate(10s);
  if (rc != 0) {
    std::cout << "palpa-sim exited " << rc << ": " << sim.err() << "\n";
  }
  fs::remove_all(dir);
}

}  // namespace

int main(int argc, char** argv) {
  std::string sim_binary = std::string(PALPA_BINARY_DIR) + "/tools/sim/palpa-sim";
  double seconds = 3.0;
  std::vector<double> speeds;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--sim" && i + 1 < argc) {
      sim_binary = argv[++i];
    } else if (a == "--seconds" && i + 1 < argc) {
      seconds = std::stod(argv[++i]);
    } else {
      speeds.push_back(std::stod(a));
    }
  }
  if (speeds.empty()) {
    speeds = {1, 2, 5, 10, 20, 50};
  }
  std::cout << "palpa-sim " << sim_binary << ", " << seconds
            << " s per speed, clients on one thread\n";
  for (double x : speeds) {
    run_speed(sim_binary, x, seconds);
  }
  return 0;
}
