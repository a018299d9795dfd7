// FRI reply latency: the client against the controller emulator at 1 kHz, beside a plain UDP echo of
// the same message size measured in the same run; idle, then with a competing CPU load on every core.
// Prints p50/p99/p99.9/max of: receive → send inside the client, the emulator-measured round trip,
// and the echo round trip, with the ratio of the FRI round trip to the echo's.
//
//   bench_fri [seconds per phase, default 60] [idle|load|both, default both]
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "drivers/fri/client_session.hpp"
#include "drivers/fri/codec.hpp"
#include "tools/sim/fri/controller_emulator.hpp"

namespace {

using namespace palpa;
using namespace palpa::fri;
using Clock = std::chrono::steady_clock;
using EchoHistogram = Histogram<5000>;  // 1 µs bins up to 5 ms

// A slow sinusoid on joint 1, so that the emulator really commands and moves.
class BenchHook : public ExplorerHook {
 public:
  std::optional<JointArray> on_cycle(const RobotState& s) noexcept override {
    if (s.session_state != SessionState::kCommandingActive || !s.message.ipo_joint_position) {
      start_.reset();
      return std::nullopt;
    }
    if (!start_) {
      start_ = *s.message.ipo_joint_position;
      t_ = 0.0;
    }
    t_ += s.sample_time;
    JointArray q = *start_;
    q[0] += 0.1 * (1.0 - std::cos(t_));
    return q;
  }

 private:
  std::optional<JointArray> start_;
  double t_ = 0.0;
};

struct Figures {
  Histogram<1000> client_handler{1000};
  Histogram<5000> fri_round_trip{1000};
  EchoHistogram echo{1000};
  std::uint64_t sent = 0, answers = 0, missed = 0, late = 0, aborted = 0, overruns = 0;
  std::uint64_t client_missed = 0, client_late = 0, echo_lost = 0;
  bool reached_active = false;
};

void print_row(const char* name, std::int64_t p50, std::int64_t p99, std::int64_t p999, std::int64_t max) {
  std::printf("  %-34s %9.1f %9.1f %9.1f %9.1f\n", name, 1e-3 * static_cast<double>(p50), 1e-3 * static_cast<double>(p99),
              1e-3 * static_cast<double>(p999), 1e-3 * static_cast<double>(max));
}

template <class H>
void print_histogram(const char* name, const H& h) {
  print_row(name, h.quantile_ns(0.5), h.quantile_ns(0.99), h.quantile_ns(0.999), h.max_ns());
}

Figures run_phase(int seconds, bool load) {
  Figures f;
  std::atomic<bool> stop{false};
  std::vector<std::thread> burners;
  if (load) {
    const unsigned cores = std::max(1U, std::thread::hardware_concurrency());
    for (unsigned i = 0; i < cores; ++i) {
      burners.emplace_back([&stop] {
        volatile std::uint64_t x = 0;
        while (!stop.load(std::memory_order_relaxed)) x = x + 1;
      });
    }
  }

  const auto loopback = asio::ip::make_address_v4("127.0.0.1");
  asio::io_context client_io;
  asio::io_context emulator_io;
  BenchHook hook;
  ClientConfig cc;
  cc.local = {loopback, 0};
  ClientSession client(client_io, cc, hook);
  client.start();
  sim::fri::EmulatorConfig ec;
  ec.client = client.local_endpoint();
  ec.send_period_ms = 1;
  sim::fri::ControllerEmulator emulator(emulator_io, ec);
  emulator.start();
  emulator.request_motion();

  // The echo: a blocking server thread, and a pinger sending a datagram of the monitoring message's
  // size every 1 ms, offset by half a period from the emulator's grid.
  std::array<std::uint8_t, kMaxDatagramSize> sample{};
  MonitoringMessage m;
  m.header = {kMonitoringMessageId, 1, 1};
  m.measured_joint_position = m.measured_torque = m.commanded_joint_position = m.commanded_torque =
      m.external_torque = m.ipo_joint_position = JointArray{};
  m.connection_info = ConnectionInfo{SessionState::kCommandingActive, Quality::kExcellent, 1U, 1U};
  m.timestamp = TimeStamp{};
  m.robot_info = RobotInfo{7, SafetyState::kNormal, std::array<DriveState, 7>{}, OperationMode::kAutomatic, ControlMode::kPosition};
  const std::size_t echo_size = encode_monitoring(m, Version::k1, JointArrayEncoding::kUnpacked, sample).value();
  asio::io_context echo_io;
  asio::ip::udp::socket echo_server(echo_io, {loopback, 0});
  asio::ip::udp::socket pinger(echo_io, {loopback, 0});
  const auto echo_endpoint = echo_server.local_endpoint();
  std::thread echo_thread([&] {
    std::array<std::uint8_t, kMaxDatagramSize> buffer{};
    asio::ip::udp::endpoint from;
    error_code e;
    while (!stop.load()) {
      const std::size_t n = echo_server.receive_from(asio::buffer(buffer), from, 0, e);
      if (e) break;
      echo_server.send_to(asio::buffer(buffer.data(), n), from, 0, e);
    }
  });
  std::thread ping_thread([&] {
    std::array<std::uint8_t, kMaxDatagramSize> buffer{};
    asio::ip::udp::endpoint from;
    auto next = Clock::now() + std::chrono::microseconds(500);
    while (!stop.load()) {
      std::this_thread::sleep_until(next);
      next += std::chrono::milliseconds(1);
      const auto t0 = Clock::now();
      error_code e;
      pinger.send_to(asio::buffer(sample.data(), echo_size), echo_endpoint, 0, e);
      if (e) continue;
      pinger.receive_from(asio::buffer(buffer), from, 0, e);
      if (e) {
        ++f.echo_lost;
        continue;
      }
      f.echo.add(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count());
    }
  });

  std::thread client_thread([&] { client_io.run(); });
  std::thread emulator_thread([&] { emulator_io.run_for(std::chrono::seconds(seconds)); });
  emulator_thread.join();
  // The emulator's io_context ran out of time: its state is safe to read from here.
  const auto& es = emulator.stats();
  f.fri_round_trip = es.round_trip;
  f.sent = es.sent;
  f.answers = es.answers;
  f.missed = es.missed;
  f.late = es.late;
  f.aborted = es.sessions_aborted;
  f.overruns = es.overruns;
  f.reached_active = es.commands_applied > 0;
  emulator.stop();

  stop = true;
  error_code ignored;
  pinger.send_to(asio::buffer(sample.data(), 1), echo_endpoint, 0, ignored);  // wake the echo server
  ping_thread.join();
  echo_server.shutdown(asio::socket_base::shutdown_both, ignored);
  echo_server.close(ignored);
  echo_thread.join();
  client_io.stop();
  client_thread.join();
  const CycleStats& cs = client.stats();
  f.client_handler = cs.handler;
  f.client_missed = cs.missed_cycles;
  f.client_late = cs.late_handler + cs.late_arrival;
  for (auto& t : burners) t.join();
  return f;
}

void report(const char* phase, const Figures& f) {
  std::printf("\n%s: %llu monitoring messages, %llu answers, missed %llu, late %llu, sessions aborted %llu, "
              "emulator overruns %llu, client missed cycles %llu, client late cycles %llu, echo lost %llu%s\n",
              phase, static_cast<unsigned long long>(f.sent), static_cast<unsigned long long>(f.answers),
              static_cast<unsigned long long>(f.missed), static_cast<unsigned long long>(f.late),
              static_cast<unsigned long long>(f.aborted), static_cast<unsigned long long>(f.overruns),
              static_cast<unsigned long long>(f.client_missed), static_cast<unsigned long long>(f.client_late),
              static_cast<unsigned long long>(f.echo_lost), f.reached_active ? "" : " (COMMANDING_ACTIVE not reached)");
  std::printf("  %-34s %9s %9s %9s %9s   (µs)\n", "", "p50", "p99", "p99.9", "max");
  print_histogram("client receive → send", f.client_handler);
  print_histogram("FRI round trip (emulator)", f.fri_round_trip);
  print_histogram("plain UDP echo round trip", f.echo);
  const auto ratio = [&](double q) {
    const auto e = f.echo.quantile_ns(q);
    return e > 0 ? static_cast<double>(f.fri_round_trip.quantile_ns(q)) / static_cast<double>(e) : 0.0;
  };
  std::printf("  FRI / echo round trip: p50 %.2f×, p99 %.2f×, p99.9 %.2f× (aim ≤ 1.5×), max %.2f×\n", ratio(0.5),
              ratio(0.99), ratio(0.999),
              f.echo.max_ns() > 0 ? static_cast<double>(f.fri_round_trip.max_ns()) / static_cast<double>(f.echo.max_ns()) : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  const int seconds = argc > 1 ? std::atoi(argv[1]) : 60;
  const std::string phases = argc > 2 ? argv[2] : "both";
  if (seconds <= 0 || (phases != "idle" && phases != "load" && phases != "both")) {
    std::fprintf(stderr, "usage: bench_fri [seconds per phase] [idle|load|both]\n");
    return 2;
  }
  std::printf("FRI client vs emulator at 1 kHz, %d s per phase, %u cores\n", seconds, std::thread::hardware_concurrency());
  if (phases != "load") report("idle", run_phase(seconds, false));
  if (phases != "idle") report("CPU load on every core", run_phase(seconds, true));
  return 0;
}
