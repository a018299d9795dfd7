// Every object of config/catalog.yaml explores to `finished` at seeds 1-5 (issue 17 item 4): for
// each object and seed a fresh palpa-sim in lockstep without a speed cap and palpad with the
// configuration it wrote, `palpactl explore` (which waits for the cell, cell_wait_ms), both stopped
// after. One pair per run rather than one per seed with the operator swapping objects: a run ends
// with the fingers opened to where it found them, and palpa-sim's operator cannot move them, so a
// pair started on the widest object would approach every narrower one from its width (the
// softball's 101 mm at 1 mm/s past approach_timeout) and one started narrow cannot take a wider
// one. Runs go kWorkers at a time: a lockstep pair passes its turn between two programs and keeps
// about one core busy. The log gives each run's outcome, wall time and estimate errors.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tests/daemon/process.hpp"

namespace palpa::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kWorkers = 3;
constexpr int kSeeds = 5;

fs::path catalog_file() {
  return fs::path(PALPA_SOURCE_DIR) / "config" / "catalog.yaml";
}

std::vector<std::string> catalog_objects() {
  std::vector<std::string> names;
  for (const auto& o : YAML::LoadFile(catalog_file().string())["objects"]) {
    names.push_back(o["name"].as<std::string>());
  }
  return names;
}

struct Outcome {
  std::string object;
  int seed = 0;
  json result;        // explore --json's result (null when palpactl gave none)
  json truth;         // palpa-sim's truth.json
  double wall = 0.0;  // s, the cell's start to its stop
  std::string log;    // palpad's and palpa-sim's stderr when the run did not finish
};

Outcome explore(const std::string& object, int seed) {
  Outcome out;
  out.object = object;
  out.seed = seed;
  const auto t0 = std::chrono::steady_clock::now();
  const TempDir dir;
  ChildOptions sim_options;
  sim_options.stdout_file = dir / "sim.log";
  sim_options.stderr_file = dir / "sim.err";
  Child sim({sim_binary().string(), "--catalog", catalog_file().string(), "--object", object,
             "--seed", std::to_string(seed), "--lockstep", "--runtime-dir", dir.path().string()},
            sim_options);
  if (wait_for_file(dir / "endpoints.json", 30s)) {
    out.truth = json::parse(read_file(dir / "truth.json"), nullptr, false);
    ChildOptions palpad_options;
    palpad_options.stdout_file = dir / "palpad.log";
    palpad_options.stderr_file = dir / "palpad.err";
    Child palpad({palpad_binary().string(), "--config", (dir / "palpad.yaml").string()},
                 palpad_options);
    const std::string socket = (dir / "palpad.sock").string();
    if (wait_for_file(socket, 30s)) {
      const RunResult r = run(
          {palpactl_binary().string(), "--socket", socket, "--json", "explore", "--label", object},
          {}, 300s);
      out.result = json::parse(r.out.substr(0, r.out.find('\n')), nullptr, false);
    }
    palpad.signal(SIGTERM);
    palpad.wait(30s);
    if (!out.result.is_object() || out.result.value("status", "") != "finished") {
      out.log = "palpad:\n" + read_file(dir / "palpad.err") + "\npalpa-sim:\n";
    }
  }
  sim.signal(SIGTERM);
  sim.wait(30s);
  if (!out.log.empty()) {
    out.log += read_file(dir / "sim.err");
  }
  out.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

// |estimate − truth| / truth in %, NaN when either is missing.
double relative(const json& estimate, const json& truth) {
  if (!estimate.is_number() || !truth.is_number() || truth.get<double>() == 0.0) {
    return std::nan("");
  }
  return 100.0 * std::abs(estimate.get<double>() / truth.get<double>() - 1.0);
}

TEST(CatalogSweep, EveryObjectFinishesAtSeedsOneToFive) {
  const std::vector<std::string> objects = catalog_objects();
  ASSERT_FALSE(objects.empty());
  std::vector<std::pair<std::string, int>> jobs;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    for (const auto& o : objects) {
      jobs.emplace_back(o, seed);
    }
  }
  std::vector<Outcome> outcomes(jobs.size());
  std::atomic<std::size_t> next{0};
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> workers;
  for (int w = 0; w < kWorkers; ++w) {
    workers.emplace_back([&] {
      for (std::size_t i = next++; i < jobs.size(); i = next++) {
        outcomes[i] = explore(jobs[i].first, jobs[i].second);
      }
    });
  }
  for (auto& w : workers) {
    w.join();
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::size_t finished = 0;
  std::printf("%-24s %4s  %-9s %7s %7s %7s  %s\n", "object", "seed", "status", "wall s", "mass %",
              "k %", "reason");
  for (const Outcome& o : outcomes) {
    const json& r = o.result;
    const bool ok = r.is_object() && r.value("status", "") == "finished";
    finished += ok ? 1 : 0;
    const double mass = r.is_object() && r["mass"].is_object()
                            ? relative(r["mass"]["value"], o.truth["mass"])
                            : std::nan("");
    const double k = r.is_object() && r["stiffness"].is_object() && o.truth["stiffness"].is_object()
                         ? relative(r["stiffness"]["k"], o.truth["stiffness"]["k"])
                         : std::nan("");
    std::printf(
        "%-24s %4d  %-9s %7.2f %7.2f %7.2f  %s\n", o.object.c_str(), o.seed,
        r.is_object() ? r.value("status", "?").c_str() : "no result", o.wall, mass, k,
        r.is_object() && r["reason"].is_string() ? r["reason"].get<std::string>().c_str() : "");
    EXPECT_TRUE(ok) << o.object << " seed " << o.seed << ": "
                    << (r.is_object() ? r.dump() : std::string("no result")) << "\n"
                    << o.log;
  }
  std::printf("%zu of %zu runs finished in %.1f s (%d at a time)\n", finished, outcomes.size(),
              total, kWorkers);
  std::fflush(stdout);
}

}  // namespace
}  // namespace palpa::test
