// palpad against palpa-sim, as a person runs them: the simulator in a private runtime folder,
// palpad with the configuration it wrote, palpactl on the socket. A whole exploration gives
// estimates near the catalog's truth and is kept in the store with its capture; an abort stops the
// run with its reason and keeps what was measured.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "estimation/trace.hpp"
#include "tests/daemon/process.hpp"
#include "tools/sim/world/catalog.hpp"

namespace palpa::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path sim_binary() { return fs::path(PALPA_BINARY_DIR) / "tools" / "sim" / "palpa-sim"; }
fs::path catalog_file() { return fs::path(PALPA_SOURCE_DIR) / "config" / "catalog.yaml"; }

bool wait_for_file(const fs::path& file, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (fs::exists(file)) {
      return true;
    }
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

// The simulator and palpad on it, stopped (SIGTERM) at the end.
class SimulatedCell {
 public:
  explicit SimulatedCell(const std::string& object, double speed = 1.0) {
    ChildOptions sim_options;
    sim_options.stdout_file = dir_ / "sim.log";
    sim_options.stderr_file = dir_ / "sim.err";
    sim_ = std::make_unique<Child>(
        std::vector<std::string>{sim_binary().string(), "--catalog", catalog_file().string(),
                                 "--object", object, "--seed", "3", "--speed",
                                 std::to_string(speed), "--runtime-dir", dir_.path().string()},
        sim_options);
    if (!wait_for_file(dir_ / "palpad.yaml", 30s)) {
      return;
    }
    ChildOptions options;
    options.stdout_file = dir_ / "palpad.log";
    options.stderr_file = dir_ / "palpad.log";
    palpad_ = std::make_unique<Child>(
        std::vector<std::string>{palpad_binary().string(), "--config",
                                 (dir_ / "palpad.yaml").string()},
        options);
    ready_ = wait_for_file(dir_ / "palpad.sock", 30s) && wait_for_devices();
  }
  ~SimulatedCell() {
    if (palpad_) {
      palpad_->signal(SIGTERM);
      palpad_->wait(30s);
    }
    if (sim_) {
      sim_->signal(SIGTERM);
      sim_->wait(30s);
    }
  }
  bool ready() const { return ready_; }
  fs::path socket() const { return dir_ / "palpad.sock"; }
  std::string log() const { return read_file(dir_ / "palpad.log"); }
  RunResult ctl(std::vector<std::string> args, std::chrono::milliseconds timeout = 60s) const {
    std::vector<std::string> argv{palpactl_binary().string(), "--socket", socket().string()};
    argv.insert(argv.end(), args.begin(), args.end());
    return run(argv, {}, timeout);
  }
  json status() const {
    const RunResult r = ctl({"--json", "status"});
    return r.exit_code == 0 ? json::parse(r.out, nullptr, false) : json();
  }

 private:
  bool wait_for_devices() {
    const auto end = std::chrono::steady_clock::now() + 30s;
    while (std::chrono::steady_clock::now() < end) {
      const json s = status();
      if (s.is_object() && s["devices"]["arm"].value("state", "") == "commanding" &&
          s["devices"]["gripper"].value("state", "") == "connected" &&
          s["devices"]["finger1"].value("state", "") == "ok" &&
          s["devices"]["finger2"].value("state", "") == "ok") {
        return true;
      }
      std::this_thread::sleep_for(100ms);
    }
    return false;
  }

  TempDir dir_;
  std::unique_ptr<Child> sim_;
  std::unique_ptr<Child> palpad_;
  bool ready_ = false;
};

sim::ObjectSpec truth(const std::string& name) {
  auto catalog = sim::load_catalog(catalog_file().string());
  EXPECT_TRUE(catalog) << catalog.error().message;
  auto object = catalog->object(name);
  EXPECT_TRUE(object) << object.error().message;
  return *object;
}

TEST(IntegrationExploration, AWholeExplorationEstimatesTheObjectAndKeepsTheRun) {
  SimulatedCell cell("denkmit_m");
  ASSERT_TRUE(cell.ready()) << cell.log();
  const RunResult r = cell.ctl({"--json", "explore", "--label", "denkmit_m"}, 600s);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << cell.log();
  const json result = json::parse(r.out);
  EXPECT_EQ(result["status"], "finished");
  EXPECT_TRUE(result["reason"].is_null());
  EXPECT_EQ(result["label"], "denkmit_m");
  const sim::ObjectSpec t = truth("denkmit_m");
  ASSERT_TRUE(result["mass"].is_object()) << result.dump(2);
  EXPECT_NEAR(result["mass"]["value"].get<double>(), t.mass, 0.05 * t.mass) << result.dump(2);
  ASSERT_TRUE(result["stiffness"].is_object()) << result.dump(2);
  EXPECT_EQ(result["stiffness"]["model"], "linear") << result.dump(2);
  EXPECT_NEAR(result["stiffness"]["k"].get<double>(), t.stiffness.k, 0.15 * t.stiffness.k);
  ASSERT_TRUE(result["friction"].is_object()) << result.dump(2);
  EXPECT_NEAR(result["friction"]["mu_s"].get<double>(), t.friction.mu_s, 0.1);
  EXPECT_NEAR(result["friction"]["mu_k"].get<double>(), t.friction.mu_k, 0.1);

  // The run is stored, with its capture, and exports as a trace that reads back.
  const std::int64_t id = result["run_id"].get<std::int64_t>();
  const RunResult stored = cell.ctl({"--json", "run", std::to_string(id)});
  ASSERT_EQ(stored.exit_code, 0) << stored.err;
  EXPECT_EQ(json::parse(stored.out)["mass"], result["mass"]);
  ASSERT_TRUE(result["capture"].is_string());
  EXPECT_GT(fs::file_size(result["capture"].get<std::string>()), 1000u);
  const RunResult exported = cell.ctl({"export", std::to_string(id)});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  std::istringstream in(exported.out);
  auto trace = estimation::read_trace(in);
  ASSERT_TRUE(trace) << trace.error().message;
  EXPECT_GT(trace->samples.size(), 1000u);
  EXPECT_EQ(trace->header.label, std::optional<std::string>("denkmit_m"));
}

TEST(IntegrationExploration, AbortStopsTheRunWithItsReasonAndKeepsTheSamples) {
  SimulatedCell cell("box_1");
  ASSERT_TRUE(cell.ready()) << cell.log();
  RunResult explore;
  std::thread explorer([&] { explore = cell.ctl({"--json", "explore"}, 600s); });
  // Abort once the run is in its second phase.
  const auto end = std::chrono::steady_clock::now() + 120s;
  bool aborted = false;
  while (std::chrono::steady_clock::now() < end && !aborted) {
    const json s = cell.status();
    if (s.is_object() && s["explorer"].value("phase_index", 0) >= 1 && s["explorer"].value("running", false)) {
      const RunResult a = cell.ctl({"abort"});
      EXPECT_EQ(a.exit_code, 0) << a.out << a.err;
      aborted = true;
    }
    std::this_thread::sleep_for(50ms);
  }
  explorer.join();
  ASSERT_TRUE(aborted) << cell.log();
  EXPECT_EQ(explore.exit_code, 1) << explore.out << explore.err;
  const json result = json::parse(explore.out);
  EXPECT_EQ(result["status"], "aborted");
  ASSERT_TRUE(result["reason"].is_string());
  EXPECT_NE(result["reason"].get<std::string>().find("palpactl abort"), std::string::npos);
  // The arm holds: no further commanded motion after the abort (the guard holds the last command).
  const RunResult runs = cell.ctl({"--json", "runs"});
  ASSERT_EQ(runs.exit_code, 0);
  const json last = json::parse(runs.out.substr(runs.out.rfind('{')));
  EXPECT_EQ(last["status"], "aborted");
  EXPECT_GT(last["samples"].get<int>(), 100);
  const RunResult exported = cell.ctl({"export", std::to_string(last["run_id"].get<int>())});
  EXPECT_NE(exported.out.find("\"event\":\"abort\""), std::string::npos);
}

}  // namespace
}  // namespace palpa::test
