// palpad on every link palpa-sim serves (issue 18 item 6), in lockstep: both fingertips read
// through the gripper's script (fingers[i].transport: wsg_script, ~45 Hz instead of 200) and on
// their serial lines (ptys) explore an object to estimates within the integration test's bounds;
// the gripper over UDP and on its serial line (a pty) connects, homes and carries a contact run.
// palpa-sim writes palpad.yaml for the links asked (--gripper-transport, --finger-transport) and
// palpad runs with it unchanged.
//
// The links on a pty run in lockstep at most 8× real time (kPtyMaxSpeed), not as fast as palpad
// answers: a pty hands the bytes written to its master over to the other side in the kernel's
// deferred work (the tty layer's flip buffer), not in the writer's turn as loopback TCP does, and a
// few ms of a busy machine in an uncapped world (~30× on this machine) are 20 cycles, past
// explorer.max_finger_age (runs on serial fingers aborted so). The others run uncapped: the
// script's fingertips are polled from palpad's FRI cycle (daemon/cell/cycle_pacer.hpp), on the
// world's time, and the gripper over UDP is loopback.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "tests/daemon/process.hpp"

namespace palpa::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// palpa-sim in lockstep (at most `max_speed` × real time; empty: uncapped) on the links `sim_args`
// ask for, and palpad with the palpad.yaml it wrote; both stopped (SIGTERM) at the end.
constexpr const char* kPtyMaxSpeed = "8";

// The cap for a link: only a pty's needs one.
std::string max_speed_for(const std::string& link) {
  return link == "serial" ? kPtyMaxSpeed : "";
}

class LinkedCell {
 public:
  LinkedCell(const std::vector<std::string>& sim_args, const std::string& max_speed) {
    ChildOptions sim_options;
    sim_options.stdout_file = dir_ / "sim.log";
    sim_options.stderr_file = dir_ / "sim.err";
    std::vector<std::string> argv{sim_binary().string(),
                                  "--catalog",
                                  (fs::path(PALPA_SOURCE_DIR) / "config" / "catalog.yaml").string(),
                                  "--object",
                                  "denkmit_m",
                                  "--seed",
                                  "3",
                                  "--lockstep",
                                  "--runtime-dir",
                                  dir_.path().string()};
    if (!max_speed.empty()) {
      argv.insert(argv.end(), {"--speed", max_speed});
    }
    argv.insert(argv.end(), sim_args.begin(), sim_args.end());
    sim_ = std::make_unique<Child>(argv, sim_options);
    if (!wait_for_file(dir_ / "endpoints.json", 30s)) {
      return;
    }
    ChildOptions palpad_options;
    palpad_options.stdout_file = dir_ / "palpad.log";
    palpad_options.stderr_file = dir_ / "palpad.err";
    palpad_ = std::make_unique<Child>(std::vector<std::string>{palpad_binary().string(), "--config",
                                                               (dir_ / "palpad.yaml").string()},
                                      palpad_options);
    truth_ = json::parse(read_file(dir_ / "truth.json"), nullptr, false);
    ready_ = wait_for_file(dir_ / "palpad.sock", 30s) && wait_for_devices();
  }
  ~LinkedCell() {
    for (auto* child : {palpad_.get(), sim_.get()}) {
      if (child != nullptr) {
        child->signal(SIGTERM);
        child->wait(30s);
      }
    }
  }
  LinkedCell(const LinkedCell&) = delete;
  LinkedCell& operator=(const LinkedCell&) = delete;

  bool ready() const { return ready_; }
  const json& truth() const { return truth_; }
  json endpoints() const { return json::parse(read_file(dir_ / "endpoints.json"), nullptr, false); }
  std::string log() const {
    return "palpad:\n" + read_file(dir_ / "palpad.err") + "\npalpa-sim:\n" +
           read_file(dir_ / "sim.err");
  }
  RunResult ctl(std::vector<std::string> args, std::chrono::milliseconds timeout = 60s) const {
    std::vector<std::string> argv{palpactl_binary().string(), "--socket",
                                  (dir_ / "palpad.sock").string()};
    argv.insert(argv.end(), args.begin(), args.end());
    return run(argv, {}, timeout);
  }
  json status() const {
    const RunResult r = ctl({"--json", "status"}, 5s);
    return r.exit_code == 0 ? json::parse(r.out, nullptr, false) : json();
  }
  // `palpactl --json explore` to its end: the result line.
  json explore(const std::vector<std::string>& args) const {
    std::vector<std::string> argv{"--json", "explore", "--label", "denkmit_m"};
    argv.insert(argv.end(), args.begin(), args.end());
    const RunResult r = ctl(argv, 600s);
    return json::parse(r.out.substr(0, r.out.find('\n')), nullptr, false);
  }

 private:
  bool wait_for_devices() const {
    return wait_for_cell_devices([this] { return status(); });
  }

  TempDir dir_;
  std::unique_ptr<Child> sim_;
  std::unique_ptr<Child> palpad_;
  json truth_;
  bool ready_ = false;
};

// The estimates within the bounds of tests/integration/exploration_test.cpp's whole runs (the
// issue's): mass within 2 %, stiffness within 5 %, both friction coefficients within 0.05.
void expect_within_bounds(const json& result, const json& truth) {
  ASSERT_TRUE(result["mass"].is_object()) << result.dump(2);
  const double mass = truth["mass"].get<double>();
  EXPECT_NEAR(result["mass"]["value"].get<double>(), mass, 0.02 * mass) << result.dump(2);
  ASSERT_TRUE(result["stiffness"].is_object()) << result.dump(2);
  EXPECT_EQ(result["stiffness"]["model"], truth["stiffness"]["model"]) << result.dump(2);
  const double k = truth["stiffness"]["k"].get<double>();
  EXPECT_NEAR(result["stiffness"]["k"].get<double>(), k, 0.05 * k) << result.dump(2);
  ASSERT_TRUE(result["friction"].is_object()) << result.dump(2);
  EXPECT_NEAR(result["friction"]["mu_s"].get<double>(), truth["mu_s"].get<double>(), 0.05)
      << result.dump(2);
  EXPECT_NEAR(result["friction"]["mu_k"].get<double>(), truth["mu_k"].get<double>(), 0.05)
      << result.dump(2);
}

// Both fingertips on one link palpad offers, a whole exploration of denkmit_m.
class FingerLink : public ::testing::TestWithParam<std::string> {};

TEST_P(FingerLink, BothFingertipsExploreAnObjectToEstimatesWithinTheBounds) {
  const std::string link = GetParam();
  const LinkedCell cell({"--finger-transport", link}, max_speed_for(link));
  ASSERT_TRUE(cell.ready()) << cell.status().dump(2) << cell.log();
  const json endpoints = cell.endpoints();
  for (const json& f : endpoints["fingers"]) {
    EXPECT_EQ(f["transport"], link) << endpoints.dump(2);
  }
  const json before = cell.status();
  const json result = cell.explore({});
  ASSERT_TRUE(result.is_object()) << cell.log();
  EXPECT_EQ(result["status"], "finished") << result.dump(2) << cell.log();
  expect_within_bounds(result, cell.truth());
  std::cout << "fingers on " << link << ": mass " << result["mass"]["value"] << " (truth "
            << cell.truth()["mass"] << "), k " << result["stiffness"]["k"] << " (truth "
            << cell.truth()["stiffness"]["k"] << "), mu_s " << result["friction"]["mu_s"]
            << ", mu_k " << result["friction"]["mu_k"] << " (truth " << cell.truth()["mu_s"] << ", "
            << cell.truth()["mu_k"]
            << "); finger 1 before the run: " << before["devices"]["finger1"].dump() << std::endl;
}

INSTANTIATE_TEST_SUITE_P(Links, FingerLink, ::testing::Values("wsg_script", "serial"));

// The gripper on one link palpad offers: connected, homed (palpad homes it on connecting), and a
// contact run, whose approach closes the gripper on the object, finishes.
class GripperLink : public ::testing::TestWithParam<std::string> {};

TEST_P(GripperLink, TheGripperConnectsHomesAndCarriesAContactRun) {
  const std::string link = GetParam();
  const LinkedCell cell({"--gripper-transport", link}, max_speed_for(link));
  ASSERT_TRUE(cell.ready()) << cell.status().dump(2) << cell.log();
  EXPECT_EQ(cell.endpoints()["gripper"]["transport"], link);
  const json result = cell.explore({"--phases", "contact"});
  ASSERT_TRUE(result.is_object()) << cell.log();
  EXPECT_EQ(result["status"], "finished") << result.dump(2) << cell.log();
  const json gripper = cell.status()["devices"]["gripper"];
  EXPECT_EQ(gripper.value("state", ""), "connected") << gripper.dump(2);
  std::cout << "gripper on " << link << ": " << gripper.dump() << std::endl;
}

INSTANTIATE_TEST_SUITE_P(Links, GripperLink, ::testing::Values("udp", "serial"));

}  // namespace
}  // namespace palpa::test
