// `palpactl ack-fault` against a palpad whose WSG 50 (the emulator, in this process) is in FAST
// STOP, as after palpad was killed: palpad's homing is refused until the acknowledgement, after it
// palpad homes the gripper; with a grip force measured it refuses unless --release is given.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "palpa/asio.hpp"

#include <csignal>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "drivers/wsg50/session.hpp"
#include "palpad_child.hpp"
#include "process.hpp"
#include "tests/common/run_until.hpp"
#include "tools/sim/wsg50/emulator.hpp"
#include "tools/sim/wsg50/finger_model.hpp"

namespace palpa::test {
namespace {

using nlohmann::json;

// The emulated WSG 50, put into FAST STOP by a client of the test's own (after an optional grasp of
// the part between its fingers); then served from a thread of its own for palpad.
class StoppedGripper {
 public:
  explicit StoppedGripper(bool holding) {
    sim::Wsg50EmulatorConfig cfg;
    cfg.start_referenced = true;
    sim::KinematicFingerConfig model;
    model.initial_width = 0.060;
    model.part_width = 0.050;
    emulator_ = std::make_unique<sim::Wsg50Emulator>(
        io_, cfg, std::make_unique<sim::KinematicFingerModel>(model));
    const auto started = emulator_->start();
    if (!started.ok()) {
      error_ = started.error().message;
      return;
    }
    wsg50::SessionConfig sc;
    sc.transport = transport::TcpOptions{"127.0.0.1", emulator_->tcp_port(), true};
    wsg50::Session client(io_, sc);
    client.start();
    if (!run_until(
            io_, [&] { return client.state().width.sequence > 0; }, 20s)) {
      error_ = "the test's client did not connect";
      return;
    }
    std::optional<wsg50::GripperResult<void>> grasped;
    if (holding) {
      client.grasp(0.050, 0.05, 10.0,
                   [&](wsg50::GripperResult<void> r) { grasped.emplace(std::move(r)); });
      if (!run_until(io_, [&] { return grasped.has_value(); }) || !*grasped) {
        error_ = "the grasp of the part failed";
        return;
      }
    }
    std::optional<wsg50::GripperResult<wsg50::Response>> stopped;
    client.request(wsg50::req::FastStop{},
                   [&](wsg50::GripperResult<wsg50::Response> r) { stopped.emplace(std::move(r)); });
    if (!run_until(io_, [&] { return stopped.has_value(); }) || !emulator_->fast_stop()) {
      error_ = "the emulator is not in FAST STOP";
      return;
    }
    bool closed = false;
    client.shutdown([&] { closed = true; });
    run_until(io_, [&] { return closed; });
    // The emulator's acceptor keeps run() going until stop().
    thread_ = std::thread([this] { io_.run(); });
  }
  ~StoppedGripper() {
    if (thread_.joinable()) {
      asio::post(io_, [this] { emulator_->stop(); });
      io_.stop();
      thread_.join();
    }
  }
  const std::string& error() const { return error_; }
  std::uint16_t port() const { return emulator_->tcp_port(); }
  bool fast_stop() const { return emulator_->fast_stop(); }

 private:
  asio::io_context io_;
  std::unique_ptr<sim::Wsg50Emulator> emulator_;
  std::thread thread_;
  std::string error_;
};

bool refused_homing(const json& g) {
  return g.value("state", "") == "not homed" && g.value("fast_stop", false) &&
         g.value("homing_error", "").find("ACCESS_DENIED") != std::string::npos;
}

TEST(DaemonGripperAck, AFastStopIsAcknowledgedAndTheGripperHomed) {
  StoppedGripper wsg(false);
  ASSERT_TRUE(wsg.error().empty()) << wsg.error();
  Palpad d(wsg.port());
  ASSERT_TRUE(d.wait_gripper(refused_homing)) << d.gripper().dump() << d.log();
  const RunResult r = d.ctl({"ack-fault"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err << d.log();
  EXPECT_EQ(r.out, "gripper: FAST STOP acknowledged; the gripper is homed\n") << r.err;
  const json g = d.gripper();
  EXPECT_EQ(g.value("homed", false), true) << g.dump();
  EXPECT_EQ(g.value("fast_stop", true), false) << g.dump();
  EXPECT_FALSE(wsg.fast_stop());
  // Nothing left to acknowledge.
  const RunResult again = d.ctl({"--json", "ack-fault"});
  EXPECT_EQ(again.exit_code, 0) << again.err;
  const json a = json::parse(again.out, nullptr, false);
  ASSERT_TRUE(a.is_object()) << again.out;
  EXPECT_EQ(a["acknowledged"], false);
  EXPECT_NE(d.log().find("gripper: acknowledging FAST STOP"), std::string::npos) << d.log();
}

TEST(DaemonGripperAck, WithAGripForceMeasuredItTakesRelease) {
  StoppedGripper wsg(true);
  ASSERT_TRUE(wsg.error().empty()) << wsg.error();
  Palpad d(wsg.port());
  ASSERT_TRUE(d.wait_gripper([](const json& g) {
    return refused_homing(g) && g.value("force", 0.0) > 1.0;
  })) << d.gripper().dump()
      << d.log();
  RunResult r = d.ctl({"ack-fault"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("it may hold an object"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("palpactl ack-fault --release"), std::string::npos) << r.err;
  EXPECT_TRUE(wsg.fast_stop()) << "refused, yet acknowledged";
  r = d.ctl({"ack-fault", "--release"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err << d.log();
  EXPECT_FALSE(wsg.fast_stop());
  EXPECT_TRUE(d.wait_gripper([](const json& g) { return g.value("homed", false); }))
      << d.gripper().dump();
}

}  // namespace
}  // namespace palpa::test
