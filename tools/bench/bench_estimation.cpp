// Estimation cost (issue 3). Run: build/<dir>/bench/bench_estimation
//   BM_ReadTrace/N         palpa-trace v1 text → Trace (the reader's strict checks included)
//   BM_Tare/N              free-air tare and Fz crosstalk calibration
//   BM_MassCom/N           rotate: settled pose means + the 10-unknown weighted LS
//   BM_PadModel/N          pad_calibration: step means + the power-law fit
//   BM_Stiffness/N         squeeze: step means + linear and power-law fits with the F test
//   BM_Friction/N          slide: slide samples + μ_s, μ_k, σ
//   BM_EstimateTrace/N     estimate_trace, everything above on one trace in memory
//   BM_EndToEnd1MB         what `palpactl estimate --json` does with a 1 MB trace: read, estimate,
//                          JSON out
//   BM_PlanRotatePoses/d   pose planner from the simulator's start pose (d = 1: with diagonals)
// N is the number of samples: a shipped simulator trace (tests/data/traces) stretched in time —
// every sample repeated or dropped, the events moved along — so each phase keeps its structure
// and the per-sample work scales. Counter `samples` is the exact count; `samples_per_s` stays
// constant across N where the cost grows linearly.
#include "estimation/estimate_json.hpp"
#include "estimation/estimate_trace.hpp"
#include "estimation/frames.hpp"
#include "estimation/friction.hpp"
#include "estimation/mass_com.hpp"
#include "estimation/pad_model.hpp"
#include "estimation/pose_planner.hpp"
#include "estimation/stiffness.hpp"
#include "estimation/trace.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace {

using namespace palpa::estimation;

// resin_block: pad calibration (rigid), rotate, slide; balea: squeeze of a linear object.
constexpr const char* kRigidTrace = "resin_block.palpa.s101.jsonl";
constexpr const char* kSoftTrace = "balea.palpa.s105.jsonl";

Trace load(const std::string& name) {
  std::ifstream in(std::string(PALPA_BENCH_SOURCE_DIR) + "/tests/data/traces/" + name);
  auto trace = read_trace(in);
  if (!trace) {
    throw std::runtime_error(name + ": " + trace.error().message);
  }
  return *trace;
}

// The trace with `target` samples: sample i of the original is repeated (or dropped) so that the
// count matches, time re-spaced at the original sampling interval, events kept before the same
// original sample.
Trace stretched(const Trace& original, std::size_t target) {
  const std::size_t n = original.samples.size();
  const double dt = original.samples[1].t - original.samples[0].t;
  Trace out;
  out.header = original.header;
  out.samples.reserve(target);
  std::vector<std::size_t> first_copy(n + 1, 0);  // index in `out` of original sample i
  for (std::size_t i = 0; i < n; ++i) {
    first_copy[i] = out.samples.size();
    const std::size_t until = (i + 1) * target / n;
    while (out.samples.size() < until) {
      Sample s = original.samples[i];
      s.t = static_cast<double>(out.samples.size()) * dt;
      out.samples.push_back(s);
    }
  }
  first_copy[n] = out.samples.size();
  for (Event e : original.events) {
    e.sample_index = first_copy[std::min(e.sample_index, n)];
    e.t = e.sample_index > 0 ? out.samples[e.sample_index - 1].t : 0.0;
    out.events.push_back(e);
  }
  return out;
}

const Trace& cached(const char* name, std::size_t samples) {
  static std::map<std::pair<std::string, std::size_t>, Trace> cache;
  const auto key = std::make_pair(std::string(name), samples);
  auto it = cache.find(key);
  if (it == cache.end()) {
    it = cache.emplace(key, stretched(load(name), samples)).first;
  }
  return it->second;
}

std::string text_of(const Trace& trace) {
  std::ostringstream out;
  if (!write_trace(out, trace)) {
    throw std::runtime_error("write_trace failed");
  }
  return out.str();
}

SensorCorrection correction_of(const Trace& trace) {
  auto c = free_air_tare(trace);
  if (!c) {
    throw std::runtime_error(c.error().message);
  }
  calibrate_crosstalk(trace, *c);
  return *c;
}

void samples_counter(benchmark::State& state, const Trace& trace) {
  state.counters["samples"] = static_cast<double>(trace.samples.size());
  // Constant across N where the cost grows linearly.
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(trace.samples.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_ReadTrace(benchmark::State& state) {
  const Trace& trace = cached(kRigidTrace, static_cast<std::size_t>(state.range(0)));
  const std::string text = text_of(trace);
  for (auto _ : state) {
    std::istringstream in(text);
    auto t = read_trace(in);
    benchmark::DoNotOptimize(t);
  }
  samples_counter(state, trace);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(text.size()));
}

void BM_Tare(benchmark::State& state) {
  const Trace& trace = cached(kSoftTrace, static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    auto c = free_air_tare(trace);
    if (c) {
      benchmark::DoNotOptimize(calibrate_crosstalk(trace, *c));
    }
    benchmark::DoNotOptimize(c);
  }
  samples_counter(state, trace);
}

void BM_MassCom(benchmark::State& state) {
  const Trace& trace = cached(kRigidTrace, static_cast<std::size_t>(state.range(0)));
  const SensorCorrection c = correction_of(trace);
  for (auto _ : state) {
    auto poses = rotate_pose_means(trace, c);
    if (!poses) {
      state.SkipWithError(poses.error().message.c_str());
    }
    auto fit = fit_mass_com(*poses, Method::kPalpa);
    benchmark::DoNotOptimize(fit);
  }
  samples_counter(state, trace);
}

void BM_PadModel(benchmark::State& state) {
  const Trace& trace = cached(kRigidTrace, static_cast<std::size_t>(state.range(0)));
  const SensorCorrection c = correction_of(trace);
  for (auto _ : state) {
    auto fit =
        fit_pad_model(step_means(trace, Phase::kPadCalibration, c), Method::kPalpa, std::nullopt);
    benchmark::DoNotOptimize(fit);
  }
  samples_counter(state, trace);
}

void BM_Stiffness(benchmark::State& state) {
  const Trace& trace = cached(kSoftTrace, static_cast<std::size_t>(state.range(0)));
  const SensorCorrection c = correction_of(trace);
  const PadEstimate pad = *trace.header.pad;
  for (auto _ : state) {
    auto fit =
        fit_stiffness(step_means(trace, Phase::kSqueeze, c), pad, Method::kPalpa, std::nullopt);
    benchmark::DoNotOptimize(fit);
  }
  samples_counter(state, trace);
}

void BM_Friction(benchmark::State& state) {
  const Trace& trace = cached(kRigidTrace, static_cast<std::size_t>(state.range(0)));
  const SensorCorrection c = correction_of(trace);
  for (auto _ : state) {
    auto f = estimate_friction(slide_samples(trace, c), Method::kPalpa);
    benchmark::DoNotOptimize(f);
  }
  samples_counter(state, trace);
}

void BM_EstimateTrace(benchmark::State& state) {
  const Trace& trace = cached(kSoftTrace, static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    Estimate e = estimate_trace(trace, "bench");
    benchmark::DoNotOptimize(e);
  }
  samples_counter(state, trace);
}

void BM_EndToEnd1MB(benchmark::State& state) {
  // Stretched until its text is 1 MB (10⁶ bytes).
  const Trace& original = cached(kSoftTrace, load(kSoftTrace).samples.size());
  const double bytes_per_sample =
      static_cast<double>(text_of(original).size()) / static_cast<double>(original.samples.size());
  const auto samples = static_cast<std::size_t>(1e6 / bytes_per_sample);
  const std::string text = text_of(cached(kSoftTrace, samples));
  for (auto _ : state) {
    std::istringstream in(text);
    auto trace = read_trace(in);
    if (!trace) {
      state.SkipWithError(trace.error().message.c_str());
    }
    const std::string json = to_json(estimate_trace(*trace, "bench")).dump();
    benchmark::DoNotOptimize(json);
  }
  state.counters["bytes"] = static_cast<double>(text.size());
  state.counters["samples"] = static_cast<double>(samples);
}

void BM_PlanRotatePoses(benchmark::State& state) {
  JointVector q0;
  q0 << 0, 0.6, 0, -1.2, 0, 1.34159, 0;
  Eigen::Matrix3d r_f_g;
  r_f_g << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  PosePlannerOptions o;
  o.diagonals = state.range(0) != 0;
  std::size_t poses = 0;
  for (auto _ : state) {
    auto plan = plan_rotate_poses(q0, r_f_g, o);
    if (!plan) {
      state.SkipWithError(plan.error().message.c_str());
    }
    poses = plan->poses.size();
    benchmark::DoNotOptimize(plan);
  }
  state.counters["poses"] = static_cast<double>(poses);
}

#define PALPA_SAMPLE_SIZES ->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)

BENCHMARK(BM_ReadTrace) PALPA_SAMPLE_SIZES;
BENCHMARK(BM_Tare) PALPA_SAMPLE_SIZES;
BENCHMARK(BM_MassCom) PALPA_SAMPLE_SIZES;
BENCHMARK(BM_PadModel) PALPA_SAMPLE_SIZES;
BENCHMARK(BM_Stiffness) PALPA_SAMPLE_SIZES;
BENCHMARK(BM_Friction) PALPA_SAMPLE_SIZES;
BENCHMARK(BM_EstimateTrace) PALPA_SAMPLE_SIZES;
BENCHMARK(BM_EndToEnd1MB)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlanRotatePoses)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
