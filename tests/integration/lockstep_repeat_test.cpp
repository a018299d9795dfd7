// Bit-for-bit runs (issue 18 item 3): in lockstep, with the world started once palpad has set up
// its devices (palpa-sim --lockstep --start-with-devices), the same catalog, object, seed and
// palpad configuration give the same run to the last digit: every row of the exported trace (the
// samples and events, after the header, which holds dates and paths) and every estimate. Two runs,
// each with a fresh palpa-sim and palpad, are held against each other, with no pinning to a CPU and
// whatever else the machine runs: what makes them the same is that a cycle handles every device
// input that came ahead of its monitoring message (docs/fri.md "Client cycle", docs/sim.md "Bit for
// bit"), not the scheduler. About 40 s: "long".
//
// The explore is sent as soon as palpad's socket is there, while the cell is still coming up: it
// waits for the cell (explorer.cell_wait_ms), whose readiness palpad judges on the FRI stream's
// clock, so the run starts at the same cycle every time. At most 4× real time, so that the
// explore is in before the gripper has homed (2 s of world time).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <csignal>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tests/daemon/process.hpp"

namespace palpa::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Run {
  json result;                    // explore --json's result
  std::vector<std::string> rows;  // the exported trace's rows after its header
  std::string log;                // palpad's and palpa-sim's stderr
};

Run explore_once(const std::string& object, const std::string& phases) {
  Run out;
  const TempDir dir;
  ChildOptions sim_options;
  sim_options.stderr_file = dir / "sim.err";
  sim_options.stdout_file = dir / "sim.log";
  Child sim({sim_binary().string(), "--catalog",
             (fs::path(PALPA_SOURCE_DIR) / "config" / "catalog.yaml").string(), "--object", object,
             "--seed", "3", "--lockstep", "--speed", "4", "--start-with-devices", "--runtime-dir",
             dir.path().string()},
            sim_options);
  EXPECT_TRUE(wait_for_file(dir / "endpoints.json", 60s)) << read_file(dir / "sim.err");
  ChildOptions palpad_options;
  palpad_options.stderr_file = dir / "palpad.err";
  palpad_options.stdout_file = dir / "palpad.log";
  Child palpad({palpad_binary().string(), "--config", (dir / "palpad.yaml").string()},
               palpad_options);
  const std::string socket = (dir / "palpad.sock").string();
  EXPECT_TRUE(wait_for_file(socket, 60s)) << read_file(dir / "palpad.err");
  const RunResult explored = run({palpactl_binary().string(), "--socket", socket, "--json",
                                  "explore", "--label", object, "--phases", phases},
                                 {}, 600s);
  out.result = json::parse(explored.out.substr(0, explored.out.find('\n')), nullptr, false);
  if (out.result.is_object() && out.result["run_id"].is_number_integer()) {
    const RunResult exported = run({palpactl_binary().string(), "--socket", socket, "export",
                                    std::to_string(out.result["run_id"].get<std::int64_t>())},
                                   {}, 120s);
    EXPECT_EQ(exported.exit_code, 0) << exported.err;
    std::istringstream lines(exported.out);
    std::string line;
    std::getline(lines, line);  // the header: the run's dates, id and paths
    while (std::getline(lines, line)) {
      out.rows.push_back(line);
    }
  }
  palpad.signal(SIGTERM);
  palpad.wait(60s);
  sim.signal(SIGTERM);
  sim.wait(60s);
  out.log =
      "palpad:\n" + read_file(dir / "palpad.err") + "\npalpa-sim:\n" + read_file(dir / "sim.err");
  return out;
}

void expect_same_runs(const std::string& object, const std::string& phases) {
  const Run first = explore_once(object, phases);
  ASSERT_TRUE(first.result.is_object()) << first.log;
  ASSERT_EQ(first.result["status"], "finished") << first.result.dump(2) << first.log;
  const Run second = explore_once(object, phases);
  ASSERT_TRUE(second.result.is_object()) << second.log;
  ASSERT_EQ(second.result["status"], "finished") << second.result.dump(2) << second.log;

  for (const char* key :
       {"mass", "com", "condition_number", "pad", "stiffness", "friction", "warnings", "reason"}) {
    EXPECT_EQ(first.result[key].dump(), second.result[key].dump()) << key;
  }
  ASSERT_GT(first.rows.size(), 100u);
  EXPECT_EQ(first.rows.size(), second.rows.size());
  const std::size_t n = std::min(first.rows.size(), second.rows.size());
  // Every differing row is counted and the first few named with the fields that differ: a single
  // stale reading and a run that drifts apart read differently.
  std::size_t differing = 0;
  std::ostringstream shown;
  for (std::size_t i = 0; i < n; ++i) {
    if (first.rows[i] == second.rows[i]) {
      continue;
    }
    if (++differing <= 5) {
      const json a = json::parse(first.rows[i], nullptr, false);
      const json b = json::parse(second.rows[i], nullptr, false);
      shown << "\n  row " << i + 1 << " (t " << a.value("t", json()).dump() << "):";
      if (a.is_object() && b.is_object()) {
        for (const auto& [field, value] : a.items()) {
          if (!b.contains(field) || b[field] != value) {
            shown << ' ' << field;
          }
        }
      }
    }
  }
  EXPECT_EQ(differing, 0u) << differing << " of " << n << " rows differ; the first:" << shown.str();
  std::cout << object << " (" << phases << "): two runs, " << n << " rows each" << std::endl;
}

TEST(LockstepRepeat, TwoRunsOfAWholeExplorationAreTheSameToTheLastBit) {
  expect_same_runs("denkmit_m", "contact,rotate,squeeze,slide");
}

}  // namespace
}  // namespace palpa::test
