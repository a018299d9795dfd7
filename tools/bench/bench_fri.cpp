// FRI reply latency: the client against the controller emulator at 1 kHz, beside a plain UDP echo
// of the same message size measured in the same run; idle, then with a competing CPU load on every
// core. Prints p50/p99/p99.9/max of: receive → send inside the client, the emulator-measured round
// trip, and the echo round trip, with the ratio of the FRI round trip to the echo's. Both round
// trips are measured the same way: from just before send_to to the kernel's arrival stamp
// (SO_TIMESTAMPNS) of the answer. The client and the echo server run SCHED_FIFO 80 (palpad's
// realtime.priority), the emulator and the pinger SCHED_FIFO 81, all four on the last CPU, where
// the system allows it (printed); the competing load runs at the normal policy on every CPU, as
// other work does.
//
//   bench_fri [seconds per phase, default 60] [idle|load|both, default both]
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "drivers/fri/client_session.hpp"
#include "drivers/fri/codec.hpp"
#include "tools/sim/fri/controller_emulator.hpp"
#include "tools/sim/fri/kernel_timestamp.hpp"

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

// SCHED_FIFO for a thread, pinned to `cpu`; false where refused (no CAP_SYS_NICE, RLIMIT_RTPRIO 0).
// All four threads share one CPU, the senders above the answerers, as in fri_emulator_long_test:
// no answer needs a cross-CPU wake-up, and the emulator's own stalls cover the client's.
bool make_realtime(std::thread& t, int priority, int cpu) {
  sched_param p{};
  p.sched_priority = priority;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<unsigned>(cpu), &set);
  return ::pthread_setschedparam(t.native_handle(), SCHED_FIFO, &p) == 0 &&
         ::pthread_setaffinity_np(t.native_handle(), sizeof set, &set) == 0;
}

double load_average() {
  double l = 0.0;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) {
      l = 0.0;
    }
    std::fclose(f);
  }
  return l;
}

struct Figures {
  Histogram<1000> client_handler{1000};
  Histogram<5000> fri_round_trip{1000};
  EchoHistogram echo{1000};
  std::uint64_t sent = 0, answers = 0, missed = 0, late = 0, aborted = 0, overruns = 0;
  std::uint64_t late_sends = 0, held_up_sends = 0, deferred_checks = 0, held_up_ticks = 0,
                stalled_answers = 0;
  std::uint64_t answered_after_missed = 0;
  bool realtime = false;
  double load_before = 0.0, load_after = 0.0;
  std::uint64_t client_missed = 0, client_late = 0, echo_lost = 0;
  std::uint64_t echo_over_period = 0;  // echo round trips above the 1 ms send period
  bool reached_active = false;
};

void print_row(const char* name, std::int64_t p50, std::int64_t p99, std::int64_t p999,
               std::int64_t max) {
  std::printf("  %-34s %9.1f %9.1f %9.1f %9.1f\n", name, 1e-3 * static_cast<double>(p50),
              1e-3 * static_cast<double>(p99), 1e-3 * static_cast<double>(p999),
              1e-3 * static_cast<double>(max));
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
        while (!stop.load(std::memory_order_relaxed)) {
          x = x + 1;
        }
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
  // The robot application: a session that bad quality closed is opened again and motion requested,
  // so that one stall does not end the measurement (sessions aborted are counted).
  asio::steady_timer application(emulator_io);
  std::function<void()> keep_commanding = [&] {
    application.expires_after(std::chrono::milliseconds(100));
    application.async_wait([&](const error_code& e) {
      if (e) {
        return;
      }
      if (emulator.state() == SessionState::kIdle) {
        emulator.open_session();
      }
      emulator.request_motion();
      keep_commanding();
    });
  };
  keep_commanding();

  // The echo: a blocking server thread, and a pinger sending a datagram of the monitoring message's
  // size every 1 ms, offset by half a period from the emulator's grid.
  std::array<std::uint8_t, kMaxDatagramSize> sample{};
  MonitoringMessage m;
  m.header = {kMonitoringMessageId, 1, 1};
  m.measured_joint_position = m.measured_torque = m.commanded_joint_position = m.commanded_torque =
      m.external_torque = m.ipo_joint_position = JointArray{};
  m.connection_info = ConnectionInfo{SessionState::kCommandingActive, Quality::kExcellent, 1U, 1U};
  m.timestamp = TimeStamp{};
  m.robot_info = RobotInfo{7, SafetyState::kNormal, std::array<DriveState, 7>{},
                           OperationMode::kAutomatic, ControlMode::kPosition};
  const std::size_t echo_size =
      encode_monitoring(m, Version::k1, JointArrayEncoding::kUnpacked, sample).value();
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
      if (e) {
        break;
      }
      echo_server.send_to(asio::buffer(buffer.data(), n), from, 0, e);
    }
  });
  const int on = 1;
  ::setsockopt(pinger.native_handle(), SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
  std::thread ping_thread([&] {
    std::array<std::uint8_t, kMaxDatagramSize> buffer{};
    auto next = Clock::now() + std::chrono::microseconds(500);
    while (!stop.load()) {
      std::this_thread::sleep_until(next);
      next += std::chrono::milliseconds(1);
      if (const auto now = Clock::now(); now > next) {
        next = now + std::chrono::microseconds(500);
      }
      const auto t0 = Clock::now();
      error_code e;
      pinger.send_to(asio::buffer(sample.data(), echo_size), echo_endpoint, 0, e);
      if (e) {
        continue;
      }
      const auto arrived = sim::fri::receive_stamped(pinger.native_handle(), buffer);
      if (!arrived) {
        ++f.echo_lost;
        continue;
      }
      const auto ns =
          std::chrono::duration_cast<std::chrono::nanoseconds>(arrived->arrival - t0).count();
      f.echo.add(ns);
      if (ns > 1'000'000) {
        ++f.echo_over_period;  // what the emulator would rate late or missed
      }
    }
  });

  f.load_before = load_average();
  std::thread client_thread([&] { client_io.run(); });
  std::thread emulator_thread([&] { emulator_io.run_for(std::chrono::seconds(seconds)); });
  const int cpu = static_cast<int>(std::max(1U, std::thread::hardware_concurrency())) - 1;
  f.realtime = make_realtime(client_thread, 80, cpu) && make_realtime(echo_thread, 80, cpu) &&
               make_realtime(emulator_thread, 81, cpu) && make_realtime(ping_thread, 81, cpu);
  emulator_thread.join();
  f.load_after = load_average();
  // The emulator's io_context ran out of time: its state is safe to read from here.
  const auto& es = emulator.stats();
  f.fri_round_trip = es.round_trip;
  f.sent = es.sent;
  f.answers = es.answers;
  f.missed = es.missed;
  f.late = es.late;
  f.aborted = es.sessions_aborted;
  f.overruns = es.overruns;
  f.late_sends = es.late_sends;
  f.held_up_sends = es.held_up_sends;
  f.deferred_checks = es.deferred_checks;
  f.held_up_ticks = es.held_up_ticks;
  f.stalled_answers = es.stalled_answers;
  f.answered_after_missed = es.answered_after_missed;
  f.reached_active = es.commands_applied > 0;
  emulator.stop();

  stop = true;
  error_code ignored;
  pinger.send_to(asio::buffer(sample.data(), 1), echo_endpoint, 0,
                 ignored);  // wake the echo server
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
  for (auto& t : burners) {
    t.join();
  }
  return f;
}

void report(const char* phase, const Figures& f) {
  std::printf("\n%s: threads %s, load average %.2f at the start, %.2f at the end\n", phase,
              f.realtime ? "SCHED_FIFO" : "normal policy (SCHED_FIFO refused)", f.load_before,
              f.load_after);
  std::printf(
      "  %llu monitoring messages, %llu answers; the client's: missed %llu, late %llu, sessions "
      "aborted %llu%s\n",
      static_cast<unsigned long long>(f.sent), static_cast<unsigned long long>(f.answers),
      static_cast<unsigned long long>(f.missed), static_cast<unsigned long long>(f.late),
      static_cast<unsigned long long>(f.aborted),
      f.reached_active ? "" : " (COMMANDING_ACTIVE not reached)");
  std::printf(
      "  the emulator's own: overruns %llu, late sends %llu, held-up sends %llu, deferred checks "
      "%llu, "
      "held-up ticks %llu, stalled answers %llu; answered after missed %llu; "
      "client missed cycles %llu, client late cycles %llu; echo lost %llu, echo over 1 ms %llu\n",
      static_cast<unsigned long long>(f.overruns), static_cast<unsigned long long>(f.late_sends),
      static_cast<unsigned long long>(f.held_up_sends),
      static_cast<unsigned long long>(f.deferred_checks),
      static_cast<unsigned long long>(f.held_up_ticks),
      static_cast<unsigned long long>(f.stalled_answers),
      static_cast<unsigned long long>(f.answered_after_missed),
      static_cast<unsigned long long>(f.client_missed),
      static_cast<unsigned long long>(f.client_late), static_cast<unsigned long long>(f.echo_lost),
      static_cast<unsigned long long>(f.echo_over_period));
  std::printf("  %-34s %9s %9s %9s %9s   (µs)\n", "", "p50", "p99", "p99.9", "max");
  print_histogram("client receive → send", f.client_handler);
  print_histogram("FRI round trip (emulator)", f.fri_round_trip);
  print_histogram("plain UDP echo round trip", f.echo);
  const auto ratio = [&](double q) {
    const auto e = f.echo.quantile_ns(q);
    return e > 0 ? static_cast<double>(f.fri_round_trip.quantile_ns(q)) / static_cast<double>(e)
                 : 0.0;
  };
  std::printf(
      "  FRI / echo round trip: p50 %.2f×, p99 %.2f×, p99.9 %.2f× (aim ≤ 1.5×), max %.2f×\n",
      ratio(0.5), ratio(0.99), ratio(0.999),
      f.echo.max_ns() > 0
          ? static_cast<double>(f.fri_round_trip.max_ns()) / static_cast<double>(f.echo.max_ns())
          : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  const int seconds = argc > 1 ? std::atoi(argv[1]) : 60;
  const std::string phases = argc > 2 ? argv[2] : "both";
  if (seconds <= 0 || (phases != "idle" && phases != "load" && phases != "both")) {
    std::fprintf(stderr, "usage: bench_fri [seconds per phase] [idle|load|both]\n");
    return 2;
  }
  std::printf("FRI client vs emulator at 1 kHz, %d s per phase, %u cores\n", seconds,
              std::thread::hardware_concurrency());
  if (phases != "load") {
    report("idle", run_phase(seconds, false));
  }
  if (phases != "idle") {
    report("CPU load on every core", run_phase(seconds, true));
  }
  return 0;
}
