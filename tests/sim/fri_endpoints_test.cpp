// palpa-sim's FRI endpoints for clients other than palpad (tools/sim/fri/controller_endpoints.hpp,
// docs/sim.md "Your own FRI client against palpa-sim"): a client making the KUKA SDK's socket
// calls (sdk_pattern_client.hpp) reaches COMMANDING_ACTIVE against --fri-endpoint reply and
// --fri-endpoint netns, and the namespace is gone when palpa-sim ends; on the default loopback
// endpoints its bind fails.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tests/daemon/process.hpp"
#include "tests/sim/sdk_pattern_client.hpp"
#include "tools/sim/sim_process.hpp"

namespace palpa::sim {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kSim = std::string(PALPA_BINARY_DIR) + "/tools/sim/palpa-sim";
const std::string kCatalog = std::string(PALPA_SOURCE_DIR) + "/config/catalog.yaml";

// The runtime folder of one simulator: the project's TempDir (tests/daemon/process.hpp).
using Runtime = test::TempDir;

std::unique_ptr<SimProcess> start_sim(const Runtime& rt, const std::string& endpoint) {
  return std::make_unique<SimProcess>(
      kSim,
      std::vector<std::string>{"--catalog", kCatalog, "--object", "denkmit_m", "--seed", "3",
                               "--runtime-dir", (rt / "rt").string(), "--fri-endpoint", endpoint});
}

// Answers until `active` messages came in COMMANDING_ACTIVE (a 5 ms period: a few seconds).
void drive_to_commanding(test::SdkPatternClient& client, std::uint64_t active) {
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (client.active < active && std::chrono::steady_clock::now() < deadline) {
    client.step(100);
  }
  EXPECT_GE(client.active, active)
      << "received " << client.received << ", last state " << fri::to_string(client.state)
      << ", undecodable " << client.undecodable;
  EXPECT_EQ(client.undecodable, 0U);
}

TEST(FriEndpoints, TheSdkWithoutAControllerAddressAnswersTheSenderOnReply) {
  Runtime rt;
  auto sim = start_sim(rt, "reply");
  ASSERT_TRUE(sim->wait_ready(20s)) << sim->err();
  const auto e = SimProcess::read_json((rt / "rt" / "endpoints.json").string());
  const auto& f = e["fri"];
  EXPECT_EQ(f["endpoint"], "reply");
  EXPECT_EQ(f["host"], "127.0.0.1");
  EXPECT_NE(f["port"], f["client_port"]);  // Q ≠ P, so that the client may bind INADDR_ANY:P
  EXPECT_EQ(f["client_bind"], "0.0.0.0");
  test::SdkPatternClient client(f["client_port"].get<std::uint16_t>(), std::nullopt);
  drive_to_commanding(client, 200);
  EXPECT_EQ(sim->terminate(10s), 0) << sim->err();
}

TEST(FriEndpoints, TheSdkBindsAnyAndConnectsToTheControllerInItsNamespace) {
  if (::geteuid() != 0) {
    GTEST_SKIP() << "--fri-endpoint netns needs root (network namespaces and a veth pair)";
  }
  Runtime rt;
  auto sim = start_sim(rt, "netns");
  const auto ready = sim->wait_ready(20s);
  if (!ready && sim->err().find("ip netns add") != std::string::npos) {
    GTEST_SKIP() << "this machine cannot create a network namespace: " << sim->err();
  }
  ASSERT_TRUE(ready) << sim->err();
  const auto e = SimProcess::read_json((rt / "rt" / "endpoints.json").string());
  const auto& f = e["fri"];
  EXPECT_EQ(f["endpoint"], "netns");
  EXPECT_EQ(f["port"], f["client_port"]);  // §3.1: the controller sends from the client's port
  const std::string netns = f["namespace"].get<std::string>();
  ASSERT_FALSE(netns.empty());
  EXPECT_TRUE(fs::exists("/run/netns/" + netns));
  const auto controller = asio::ip::make_address_v4(f["host"].get<std::string>());
  {
    test::SdkPatternClient client(f["client_port"].get<std::uint16_t>(), controller);
    drive_to_commanding(client, 200);
  }
  EXPECT_EQ(sim->terminate(10s), 0) << sim->err();
  EXPECT_FALSE(fs::exists("/run/netns/" + netns)) << "palpa-sim left its namespace behind";
}

// Why the other two exist: on the default endpoints the controller holds 127.0.0.2:P, so the SDK's
// bind of INADDR_ANY:P fails, as the SDK's LBRJointSineOverlay reports it.
TEST(FriEndpoints, OnLoopbackTheSdksBindOfAnyFails) {
  Runtime rt;
  auto sim = start_sim(rt, "loopback");
  ASSERT_TRUE(sim->wait_ready(20s)) << sim->err();
  const auto e = SimProcess::read_json((rt / "rt" / "endpoints.json").string());
  const auto port = e["fri"]["client_port"].get<std::uint16_t>();
  try {
    test::SdkPatternClient client(port, asio::ip::make_address_v4("127.0.0.2"));
    ADD_FAILURE() << "bind of INADDR_ANY:" << port << " succeeded";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("binding port number"), std::string::npos)
        << error.what();
  }
  EXPECT_EQ(sim->terminate(10s), 0) << sim->err();
}

TEST(FriEndpoints, AnUnknownEndpointIsRefusedWithTheChoices) {
  Runtime rt;
  auto sim = start_sim(rt, "ethernet");
  EXPECT_NE(sim->wait_exit(20s), 0);
  EXPECT_NE(sim->err().find("--fri-endpoint: must be one of loopback, reply, netns"),
            std::string::npos)
      << sim->err();
}

}  // namespace
}  // namespace palpa::sim
