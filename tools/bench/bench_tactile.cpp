// Fingertip processing figures. Run: build/<dir>/bench/bench_tactile
//   BM_Decode                frames/s through the decoder alone
//   BM_Pipeline/linear       bytes → volts → logic filter → de-bias → 6×25 matrix → wrench
//   BM_Pipeline/sim2_net     same with config/fingers/sim2/NET_FILE.txt (25 → 6 linear layer)
//   BM_Pipeline/net_30_20    same with a network as gen_net_files.m makes them
//                            (map-min-max → 30 tansig → 20 tansig → 6 linear → reverse)
//   BM_TwoSessions500Hz/collect  two lock-step sessions (pty + TCP) at 500 Hz for 5 s against the
//                            emulator running in another thread: CPU of the session thread, its
//                            wake-ups (voluntary context switches) per period; answers collected
//                            at the next grid point (LockstepOptions::collect_on_next_request)
//   BM_TwoSessions500Hz/prompt   the same with each answer read as it arrives
// Counter pct_core_2x500Hz: the share of one core that two fingers at 500 frames/s cost.
#include "drivers/tactile/finger_pipeline.hpp"
#include "drivers/tactile/frame_codec.hpp"
#include "drivers/tactile/linear_calibration.hpp"
#include "drivers/tactile/lockstep_session.hpp"
#include "drivers/tactile/network_calibration.hpp"
#include "tools/sim/tactile/finger_emulator.hpp"

#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace palpa::tactile;
namespace st = palpa::sim::tactile;

std::string finger_file(const std::string& name) {
  return std::string(PALPA_BENCH_SOURCE_DIR) + "/config/fingers/" + name;
}

// Two slightly different frames, alternated, so that the filter and the bias see real data.
std::array<Frame, 2> frames() {
  std::array<Frame, 2> f{};
  for (std::size_t k = 0; k < kTaxelCount; ++k) {
    for (std::size_t i = 0; i < 2; ++i) {
      const unsigned c = 1800U + 10U * static_cast<unsigned>(k) + static_cast<unsigned>(i);
      f[i][2 * k] = static_cast<std::uint8_t>(c & 0xFF);
      f[i][2 * k + 1] = static_cast<std::uint8_t>(c >> 8);
    }
  }
  return f;
}

std::shared_ptr<const Calibration> network_30_20() {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  const auto fill = [&](std::size_t n) {
    std::vector<double> v(n);
    for (double& x : v) {
      x = u(rng);
    }
    return v;
  };
  std::vector<NetworkLayer> layers;
  layers.push_back({LayerKind::kMapMinMax,
                    25,
                    25,
                    Activation::kLinear,
                    std::vector<double>(25, -1.0),
                    std::vector<double>(25, 1.0),
                    {}});
  layers.push_back(
      {LayerKind::kFullyConnected, 25, 30, Activation::kTansig, fill(30), {}, fill(750)});
  layers.push_back(
      {LayerKind::kFullyConnected, 30, 20, Activation::kTansig, fill(20), {}, fill(600)});
  layers.push_back(
      {LayerKind::kFullyConnected, 20, 6, Activation::kLinear, fill(6), {}, fill(120)});
  layers.push_back({LayerKind::kMapMinMaxReverse,
                    6,
                    6,
                    Activation::kLinear,
                    std::vector<double>(6, -20.0),
                    std::vector<double>(6, 20.0),
                    {}});
  auto net = NetworkCalibration::from_layers(std::move(layers), "net_30_20");
  if (!net) {
    return nullptr;
  }
  return std::make_shared<NetworkCalibration>(std::move(net).value());
}

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct CpuSplit {
  double user = 0.0, system = 0.0;
  double voluntary = 0.0, involuntary = 0.0;  // context switches: sleeps (wake-ups), preemptions
};

CpuSplit thread_rusage() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return {static_cast<double>(u.ru_utime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec),
          static_cast<double>(u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_stime.tv_usec),
          static_cast<double>(u.ru_nvcsw), static_cast<double>(u.ru_nivcsw)};
}

void per_frame_counters(benchmark::State& state, double cpu_seconds) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  const double per_frame =
      cpu_seconds / static_cast<double>(std::max<benchmark::IterationCount>(state.iterations(), 1));
  state.counters["cpu_ns_per_frame"] = 1e9 * per_frame;
  // cpu s per frame × 1000 frames/s (two fingers at 500 Hz) × 100 %
  state.counters["pct_core_2x500Hz"] = per_frame * 1000.0 * 100.0;
}

void BM_Decode(benchmark::State& state) {
  const auto f = frames();
  std::size_t i = 0;
  for (auto _ : state) {
    auto counts = decode_frame(f[i++ & 1U]);
    benchmark::DoNotOptimize(counts);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_Decode);

void BM_Pipeline(benchmark::State& state, const std::shared_ptr<const Calibration>& calibration) {
  if (!calibration) {
    state.SkipWithError("calibration did not load");
    return;
  }
  FingerPipeline pipeline(calibration, PipelineOptions{});
  const auto f = frames();
  Wrench w;
  for (int i = 0; i < 200; ++i) {
    (void)pipeline.process(f[static_cast<std::size_t>(i) & 1U], w);
  }
  std::size_t i = 0;
  const double cpu0 = thread_cpu_seconds();
  for (auto _ : state) {
    benchmark::DoNotOptimize(pipeline.process(f[i++ & 1U], w));
    benchmark::DoNotOptimize(w);
  }
  per_frame_counters(state, thread_cpu_seconds() - cpu0);
}

std::shared_ptr<const Calibration> from_file(const std::string& name) {
  auto c = load_calibration(finger_file(name));
  return c ? std::shared_ptr<const Calibration>(std::move(c).value()) : nullptr;
}

BENCHMARK_CAPTURE(BM_Pipeline, linear, from_file("sim1/K_sim1.txt"));
BENCHMARK_CAPTURE(BM_Pipeline, sim2_net, from_file("sim2/NET_FILE.txt"));
BENCHMARK_CAPTURE(BM_Pipeline, net_30_20, network_30_20());

FingerOptions named(const char* name) {
  FingerOptions o;
  o.name = name;
  return o;
}

void BM_TwoSessions500Hz(benchmark::State& state, bool collect) {
  for (auto _ : state) {
    palpa::asio::io_context sim_io;
    palpa::asio::io_context io;
    auto clock = std::make_shared<st::RealTimeClock>();
    auto zero =
        std::make_shared<st::FunctionWrenchSource>([](double) { return Wrench::Zero().eval(); });
    std::shared_ptr<st::FingerEmulator> emulators[2];
    for (int i = 0; i < 2; ++i) {
      auto model = st::FingerModel::from_file(finger_file("sim1/K_sim1.txt"), st::SensorEffects{},
                                              static_cast<std::uint64_t>(i));
      st::EmulatorOptions eo;
      eo.pty = i == 0;
      eo.tcp = i == 1;
      auto e = model
                   ? st::FingerEmulator::create(sim_io, std::move(model).value(), zero, clock, eo)
                   : palpa::Result<std::shared_ptr<st::FingerEmulator>>(palpa::fail(model.error()));
      if (!e) {
        state.SkipWithError(e.error().message.c_str());
        return;
      }
      emulators[i] = *e;
    }
    std::optional work(palpa::asio::require(sim_io.get_executor(),
                                            palpa::asio::execution::outstanding_work.tracked));
    CpuSplit sim_cpu;
    std::thread sim_thread([&] {
      const CpuSplit c0 = thread_rusage();
      sim_io.run();
      const CpuSplit c1 = thread_rusage();
      sim_cpu = {c1.user - c0.user, c1.system - c0.system};
    });

    std::shared_ptr<TactileFinger> fingers[2] = {
        TactileFinger::create(io, from_file("sim1/K_sim1.txt"), named("finger1")),
        TactileFinger::create(io, from_file("sim2/NET_FILE.txt"), named("finger2"))};
    LockstepOptions lo;
    lo.collect_on_next_request = collect;
    auto s1 = LockstepSession::create(
        io, fingers[0],
        std::make_unique<SerialFingerLink>(
            io, palpa::transport::SerialLineOptions{emulators[0]->pty_path(), 1'000'000, 1, true}),
        lo);
    auto s2 = LockstepSession::create(
        io, fingers[1], std::make_unique<TcpFingerLink>(io, "127.0.0.1", emulators[1]->tcp_port()),
        lo);
    s1->start();
    s2->start();
    const CpuSplit c0 = thread_rusage();
    const auto t0 = std::chrono::steady_clock::now();
    io.run_for(std::chrono::seconds(5));
    const CpuSplit c1 = thread_rusage();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double user = c1.user - c0.user, system = c1.system - c0.system;
    s1->stop();
    s2->stop();
    io.poll();
    palpa::asio::post(sim_io, [&] {
      for (auto& e : emulators) {
        e->close();
      }
      work.reset();
    });
    sim_thread.join();
    const double frames =
        static_cast<double>(fingers[0]->stats().frames + fingers[1]->stats().frames);
    state.counters["session_thread_pct_core"] = 100.0 * (user + system) / wall;
    state.counters["session_user_pct"] = 100.0 * user / wall;
    state.counters["session_sys_pct"] = 100.0 * system / wall;
    // The cost at the nominal 1000 frames/s, from the cost per frame actually received.
    state.counters["session_us_per_frame"] = frames > 0 ? 1e6 * (user + system) / frames : 0.0;
    state.counters["pct_core_at_2x500Hz"] =
        frames > 0 ? 100.0 * 1000.0 * (user + system) / frames : 0.0;
    // Per period of 2 ms (both fingers): how often the session thread slept and was woken again,
    // and how often it was preempted (load, not the sessions' doing).
    const double periods = 500.0 * wall;
    double load[1] = {0.0};
    state.counters["load_avg_1min"] = getloadavg(load, 1) == 1 ? load[0] : -1.0;
    state.counters["session_wakeups_per_period"] = (c1.voluntary - c0.voluntary) / periods;
    state.counters["session_preempted_per_period"] = (c1.involuntary - c0.involuntary) / periods;
    state.counters["emulator_thread_pct_core"] = 100.0 * (sim_cpu.user + sim_cpu.system) / wall;
    state.counters["finger1_frames_per_s"] = static_cast<double>(fingers[0]->stats().frames) / wall;
    state.counters["finger2_frames_per_s"] = static_cast<double>(fingers[1]->stats().frames) / wall;
    state.counters["timeouts"] =
        static_cast<double>(fingers[0]->stats().timeouts + fingers[1]->stats().timeouts);
  }
}
BENCHMARK_CAPTURE(BM_TwoSessions500Hz, collect, true)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_TwoSessions500Hz, prompt, false)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
