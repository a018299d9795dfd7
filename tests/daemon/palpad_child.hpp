// palpad as a child process whose gripper is a WSG 50 emulator on `gripper_port` (in the test's own
// process), with palpactl to talk to it: the daemon tests of the gripper share it.
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <csignal>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"

namespace palpa::test {

class Palpad {
 public:
  // `gripper_lines`: more keys of the gripper section, each "  key: value\n".
  explicit Palpad(std::uint16_t gripper_port, const std::string& gripper_lines = "") {
    std::string config = test_config(dir_ / "palpad.sock");
    const std::string fixed = "gripper:\n  host: 127.0.0.1\n  port: 11000\n";
    const auto at = config.find(fixed);
    EXPECT_NE(at, std::string::npos) << config;
    config.replace(at, fixed.size(),
                   "gripper:\n  host: 127.0.0.1\n  port: " + std::to_string(gripper_port) + "\n" +
                       gripper_lines);
    write_file(dir_ / "palpad.yaml", config);
    ChildOptions options;
    options.stderr_file = dir_ / "palpad.log";
    child_ = std::make_unique<Child>(std::vector<std::string>{palpad_binary().string(), "--config",
                                                              (dir_ / "palpad.yaml").string()},
                                     options);
  }
  ~Palpad() {
    child_->signal(SIGTERM);
    (void)child_->wait(30s);
  }
  RunResult ctl(std::vector<std::string> args) const {
    args.insert(args.begin(),
                {palpactl_binary().string(), "--socket", (dir_ / "palpad.sock").string()});
    return run(args);
  }
  nlohmann::json gripper() const {
    const RunResult r = ctl({"status", "--json"});
    const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
    return j.is_object() && j.contains("devices") ? j["devices"].value("gripper", nlohmann::json())
                                                  : nlohmann::json();
  }
  // Waits until the gripper's status satisfies `until` (a hang guard, not a timing check).
  bool wait_gripper(const std::function<bool(const nlohmann::json&)>& until) const {
    for (int i = 0; i < 600; ++i) {
      const nlohmann::json g = gripper();
      if (g.is_object() && until(g)) {
        return true;
      }
      std::this_thread::sleep_for(100ms);
    }
    return false;
  }
  std::string log() const { return read_file(dir_ / "palpad.log"); }

 private:
  TempDir dir_;
  std::unique_ptr<Child> child_;
};

}  // namespace palpa::test
