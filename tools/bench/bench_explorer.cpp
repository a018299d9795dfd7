// What palpad's io thread does between two FRI cycles when a run begins: Explorer::start(). Run:
// build/<dir>/bench/bench_explorer [--mlockall] [Google Benchmark options]
//   BM_ExplorerConstruct     a new explorer, the samples' storage for max_run_time (600 s at 100
//   Hz)
//                            reserved: palpad does this once, at start-up
//   BM_ExplorerStart/p       start() on an explorer that has run before, then abort() and the cycle
//                            that ends the run: the motion planning (lift and rotate poses, slide
//                            ends) and the trace's reset. p = 0: contact, squeeze (no arm motion to
//                            plan); p = 1: contact, rotate, squeeze, slide (palpad's default)
// --mlockall first locks all memory as palpad does (realtime.mlockall: true), so that new pages are
// faulted in at once, as in palpad; without it the pages of a reserve are faulted in on first use.
// The mmap threshold is fixed at glibc's default so that every construction maps fresh pages, as
// palpad's first run did (glibc would otherwise raise it after the first free and reuse the heap).
// Figures only: nothing is asserted.
#include <malloc.h>
#include <sys/mman.h>

#include <benchmark/benchmark.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "daemon/explorer/explorer.hpp"
#include "palpa/errno_text.hpp"
#include "robot/kinematics.hpp"

namespace {

using namespace palpa::daemon::explorer;
using palpa::estimation::Phase;

struct NullGripper final : GripperPort {
  void command(const GripperCommand&) noexcept override {}
};

struct NullSink final : RunSink {
  void sample(const palpa::estimation::Sample&) noexcept override {}
  void event(const palpa::estimation::Event&) noexcept override {}
  void progress(const Progress&) noexcept override {}
  void phase_ended(Phase) noexcept override {}
  void finished(const RunOutcome&) noexcept override {}
};

// The simulator's start pose and tool (as bench_estimation's pose planner figure).
ExplorerOptions bench_options() {
  ExplorerOptions o;
  o.rotation_flange_grasp << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  o.d_offset = -0.008;
  return o;
}

CycleInput bench_input(const ExplorerOptions& o) {
  CycleInput in;
  in.q << 0, 0.6, 0, -1.2, 0, 1.34159, 0;
  in.rotation_base_grasp = palpa::estimation::grasp_rotation(in.q, o.rotation_flange_grasp);
  in.commanding = true;
  for (auto& f : in.fingers) {
    f.ok = true;
  }
  in.gripper.connected = true;
  in.gripper.width = 0.07;
  return in;
}

void BM_ExplorerConstruct(benchmark::State& state) {
  const ExplorerOptions o = bench_options();
  NullGripper gripper;
  NullSink sink;
  std::size_t capacity = 0;
  for (auto _ : state) {
    Explorer explorer(o, gripper, sink);
    capacity = explorer.trace().samples.capacity();
    benchmark::DoNotOptimize(explorer);
  }
  state.counters["sample_capacity"] = static_cast<double>(capacity);
  state.counters["MB"] = static_cast<double>(capacity * sizeof(palpa::estimation::Sample)) / 1e6;
}

void BM_ExplorerStart(benchmark::State& state) {
  const ExplorerOptions o = bench_options();
  NullGripper gripper;
  NullSink sink;
  Explorer explorer(o, gripper, sink);
  CycleInput in = bench_input(o);
  (void)explorer.cycle(in);  // the joint positions the motions are planned from
  ExploreRequest request;
  request.label = "bench";
  request.phases = state.range(0) == 0 ? std::vector<Phase>{Phase::kContact, Phase::kSqueeze}
                                       : std::vector<Phase>{Phase::kContact, Phase::kRotate,
                                                            Phase::kSqueeze, Phase::kSlide};
  for (auto _ : state) {
    if (auto s = explorer.start(request); !s) {
      state.SkipWithError(s.error().message.c_str());
      break;
    }
    explorer.abort("bench");
    in.t += in.dt;
    (void)explorer.cycle(in);
    if (explorer.running()) {
      state.SkipWithError("the run did not end at the cycle after abort()");
      break;
    }
  }
}

}  // namespace

BENCHMARK(BM_ExplorerConstruct)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExplorerStart)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  std::vector<char*> args;
  bool lock = false;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--mlockall") {
      lock = true;
    } else {
      args.push_back(argv[i]);
    }
  }
  if (lock) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      std::fprintf(stderr, "bench_explorer: mlockall: %s (figures without it)\n",
                   palpa::errno_text(errno).c_str());
    } else {
      std::fprintf(stderr, "bench_explorer: all memory locked, as palpad with realtime.mlockall\n");
    }
  }
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) {
    return 2;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
