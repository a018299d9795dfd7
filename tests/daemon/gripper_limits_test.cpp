// palpad sets the WSG 50's force limit (gripper.force_limit) and soft limits on connect and reads
// them back (drivers/wsg50/session.hpp "Limits", protocols.md §1.7 0x32–0x35): the emulator, in
// this process, starts at its default force limit and holds palpad's after the connect; a gripper
// that reads back another value is a limits fault naming the key, the value asked and the value
// read.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "palpa/asio.hpp"

#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "palpad_child.hpp"
#include "process.hpp"
#include "tools/sim/wsg50/emulator.hpp"

namespace palpa::test {
namespace {

using nlohmann::json;

// The emulated WSG 50 served from a thread of its own; its state is read on that thread.
class ServedGripper {
 public:
  explicit ServedGripper(sim::Wsg50EmulatorConfig cfg) {
    cfg.start_referenced = true;
    emulator_ = std::make_unique<sim::Wsg50Emulator>(io_, cfg);
    const auto started = emulator_->start();
    if (!started.ok()) {
      error_ = started.error().message;
      return;
    }
    thread_ = std::thread([this] { io_.run(); });  // the acceptor keeps run() going until stop()
  }
  ~ServedGripper() {
    if (thread_.joinable()) {
      asio::post(io_, [this] { emulator_->stop(); });
      io_.stop();
      thread_.join();
    }
  }
  const std::string& error() const { return error_; }
  // Runs `f` on the emulator's thread and returns its value.
  template <class F>
  auto on_io(F f) -> decltype(f()) {
    std::promise<decltype(f())> p;
    auto result = p.get_future();
    asio::post(io_, [&] { p.set_value(f()); });
    return result.get();
  }
  std::uint16_t port() const { return emulator_->tcp_port(); }
  double force_limit() {
    return on_io([this] { return emulator_->force_limit(); });
  }
  std::optional<wsg50::SoftLimits> soft_limits() {
    return on_io([this] { return emulator_->soft_limits(); });
  }

 private:
  asio::io_context io_;
  std::unique_ptr<sim::Wsg50Emulator> emulator_;
  std::thread thread_;
  std::string error_;
};

TEST(DaemonGripperLimits, PalpadSetsTheForceLimitAndSoftLimitsOnConnect) {
  ServedGripper wsg({});
  ASSERT_TRUE(wsg.error().empty()) << wsg.error();
  EXPECT_EQ(wsg.force_limit(), 40.0);  // the emulator's power-up default
  EXPECT_FALSE(wsg.soft_limits().has_value());
  Palpad d(wsg.port(), "  force_limit: 20\n  soft_limit_minus: 0.002\n  soft_limit_plus: 0.105\n");
  ASSERT_TRUE(d.wait_gripper([](const json& g) { return g.value("limits", "") != "pending"; }))
      << d.gripper().dump() << d.log();
  const json g = d.gripper();
  EXPECT_EQ(g.value("limits", ""), "verified") << g.dump() << d.log();
  EXPECT_EQ(g.value("force_limit", 0.0), 20.0) << g.dump();
  EXPECT_EQ(wsg.force_limit(), 20.0);
  const auto soft = wsg.soft_limits();
  ASSERT_TRUE(soft.has_value());
  EXPECT_FLOAT_EQ(soft->minus_mm, 2.0F);
  EXPECT_FLOAT_EQ(soft->plus_mm, 105.0F);
  EXPECT_TRUE(d.wait_gripper([](const json& j) { return j.value("homed", false); }))
      << d.gripper().dump();
  EXPECT_NE(d.log().find("gripper: force limit 20 N"), std::string::npos) << d.log();
}

TEST(DaemonGripperLimits, AForceLimitReadBackThatDiffersIsADeviceFault) {
  sim::Wsg50EmulatorConfig cfg;
  cfg.limits.nominal_force = 15.0F;  // the emulator clamps what is asked above it
  ServedGripper wsg(cfg);
  ASSERT_TRUE(wsg.error().empty()) << wsg.error();
  Palpad d(wsg.port(), "  force_limit: 20\n");
  ASSERT_TRUE(d.wait_gripper([](const json& g) { return g.value("limits", "") == "fault"; }))
      << d.gripper().dump() << d.log();
  const json g = d.gripper();
  const std::string fault =
      "gripper.force_limit: force limit: asked 20 N, the gripper reads back 15 N";
  EXPECT_EQ(g.value("limits_fault", ""), fault) << g.dump();
  EXPECT_EQ(g.value("state", ""), "limits fault: " + fault) << g.dump();
  EXPECT_NE(d.log().find("limits fault, the gripper is not used for a run: " + fault),
            std::string::npos)
      << d.log();
}

}  // namespace
}  // namespace palpa::test
