// palpa-sim's --gripper-transport and --finger-transport: for every link asked, palpad.yaml names
// it (and palpad --check-config accepts the file), endpoints.json says where it is, and the link
// answers: the gripper's session over UDP and on its pty, both fingertips' frames in the answer to
// the gripper's script. A bad link name is a usage error. (Whole explorations on each link:
// tests/integration/transports_test.cpp.)
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "drivers/tactile/frame_codec.hpp"
#include "drivers/wsg50/session.hpp"
#include "palpa/asio.hpp"
#include "tests/common/run_until.hpp"
#include "tools/sim/sim_process.hpp"

namespace palpa::sim {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using palpa::test::run_until;

const std::string kSim = std::string(PALPA_BINARY_DIR) + "/tools/sim/palpa-sim";
const std::string kPalpad = std::string(PALPA_BINARY_DIR) + "/daemon/palpad";
const std::string kCatalog = std::string(PALPA_SOURCE_DIR) + "/config/catalog.yaml";

// A simulator on the links `args` ask for, in a fresh folder (removed at the end).
struct LinkedSim {
  fs::path dir;
  std::unique_ptr<SimProcess> process;
  nlohmann::json endpoints;
  YAML::Node palpad;

  explicit LinkedSim(const std::vector<std::string>& args) {
    std::string t = (fs::temp_directory_path() / "palpa-sim-links.XXXXXX").string();
    if (::mkdtemp(t.data()) == nullptr) {
      throw std::runtime_error("mkdtemp failed");
    }
    dir = t;
    std::vector<std::string> argv{"--catalog", kCatalog,        "--object",
                                  "denkmit_m", "--runtime-dir", (dir / "rt").string()};
    argv.insert(argv.end(), args.begin(), args.end());
    process = std::make_unique<SimProcess>(kSim, argv);
    if (!process->wait_ready(20s)) {
      throw std::runtime_error("palpa-sim not ready: " + process->err());
    }
    endpoints = SimProcess::read_json((dir / "rt" / "endpoints.json").string());
    palpad = YAML::LoadFile((dir / "rt" / "palpad.yaml").string());
  }
  ~LinkedSim() {
    process->terminate(10s);
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  LinkedSim(const LinkedSim&) = delete;
  LinkedSim& operator=(const LinkedSim&) = delete;

  void expect_palpad_accepts() const {
    const auto check =
        run_to_end(kPalpad, {"--check-config", (dir / "rt" / "palpad.yaml").string()});
    EXPECT_EQ(check.exit_code, 0) << check.err;
  }
};

// The session homes the gripper on `transport` (palpad's own driver).
void expect_homes(const wsg50::TransportConfig& transport) {
  asio::io_context io;
  wsg50::SessionConfig c;
  c.transport = transport;
  wsg50::Session session(io, c);
  session.start();
  ASSERT_TRUE(run_until(
      io, [&] { return session.connection_state() == wsg50::ConnectionState::kConnected; }));
  std::optional<wsg50::GripperResult<void>> homed;
  session.homing([&](wsg50::GripperResult<void> r) { homed.emplace(std::move(r)); });
  ASSERT_TRUE(run_until(
      io, [&] { return homed.has_value(); }, 20s));
  ASSERT_TRUE(homed->ok()) << homed->error().describe();
  // The system state's auto-update (on change) says so.
  EXPECT_TRUE(run_until(
      io, [&] { return session.state().system && session.state().system->referenced(); }));
  bool closed = false;
  session.shutdown([&] { closed = true; });
  run_until(io, [&] { return closed; });
}

TEST(SimLinks, GripperOverUdp) {
  const LinkedSim sim({"--gripper-transport", "udp"});
  const auto& g = sim.endpoints["gripper"];
  EXPECT_EQ(g["transport"], "udp");
  EXPECT_EQ(sim.palpad["gripper"]["transport"].as<std::string>(), "udp");
  EXPECT_EQ(sim.palpad["gripper"]["port"].as<int>(), g["port"].get<int>());
  EXPECT_EQ(sim.palpad["gripper"]["local_port"].as<int>(), g["local_port"].get<int>());
  sim.expect_palpad_accepts();
  transport::UdpOptions u;
  u.host = "127.0.0.1";
  u.port = g["port"].get<std::uint16_t>();
  u.local_port = 0;
  expect_homes(u);
}

TEST(SimLinks, GripperOnItsSerialLine) {
  const LinkedSim sim({"--gripper-transport", "serial"});
  const auto& g = sim.endpoints["gripper"];
  EXPECT_EQ(g["transport"], "serial");
  EXPECT_EQ(g["pty"], (sim.dir / "rt" / "gripper.pty").string());
  EXPECT_TRUE(fs::exists(g["pty_device"].get<std::string>()));
  EXPECT_EQ(sim.palpad["gripper"]["device"].as<std::string>(), g["pty"].get<std::string>());
  EXPECT_FALSE(sim.palpad["gripper"]["port"]);
  sim.expect_palpad_accepts();
  transport::SerialOptions s;
  s.device = g["pty"].get<std::string>();
  expect_homes(s);
}

TEST(SimLinks, FingertipsOnTheirSerialLines) {
  const LinkedSim sim({"--finger-transport", "serial"});
  for (std::size_t i = 0; i < 2; ++i) {
    const YAML::Node f = sim.palpad["fingers"][i];
    EXPECT_EQ(f["transport"].as<std::string>(), "serial");
    EXPECT_EQ(f["device"].as<std::string>(), sim.endpoints["fingers"][i]["pty"].get<std::string>());
    EXPECT_FALSE(f["port"]);
  }
  sim.expect_palpad_accepts();
}

TEST(SimLinks, FingertipsThroughTheGrippersScript) {
  const LinkedSim sim({"--finger-transport", "wsg_script"});
  for (std::size_t i = 0; i < 2; ++i) {
    const YAML::Node f = sim.palpad["fingers"][i];
    EXPECT_EQ(f["transport"].as<std::string>(), "wsg_script");
    EXPECT_EQ(f["script_finger"].as<std::size_t>(), i);
    EXPECT_FALSE(f["port"]);
    EXPECT_EQ(sim.endpoints["fingers"][i]["script_finger"], i);
    EXPECT_FALSE(sim.endpoints["fingers"][i].contains("pty"));
  }
  sim.expect_palpad_accepts();

  // 0xB0 answered with both fingertips' frames, each a valid §2.3 frame.
  asio::io_context io;
  wsg50::SessionConfig c;
  c.transport = transport::TcpOptions{"127.0.0.1",
                                      sim.endpoints["gripper"]["port"].get<std::uint16_t>(), true};
  wsg50::Session session(io, c);
  session.start();
  ASSERT_TRUE(run_until(
      io, [&] { return session.connection_state() == wsg50::ConnectionState::kConnected; }));
  std::optional<wsg50::GripperResult<wsg50::Response>> answer;
  session.script(wsg50::req::ScriptRead{},
                 [&](wsg50::GripperResult<wsg50::Response> r) { answer.emplace(std::move(r)); });
  ASSERT_TRUE(run_until(io, [&] { return answer.has_value(); }));
  ASSERT_TRUE(answer->ok()) << answer->error().describe();
  const auto* t = std::get_if<wsg50::ScriptTactile>(&(*answer)->data);
  ASSERT_NE(t, nullptr);
  ASSERT_TRUE(t->tactile_port1.has_value());
  EXPECT_TRUE(tactile::decode_frame(t->tactile).ok());
  EXPECT_TRUE(tactile::decode_frame(*t->tactile_port1).ok());
  bool closed = false;
  session.shutdown([&] { closed = true; });
  run_until(io, [&] { return closed; });
}

TEST(SimLinks, AnUnknownLinkIsAUsageError) {
  for (const auto& args : std::vector<std::vector<std::string>>{{"--gripper-transport", "can"},
                                                                {"--finger-transport", "wifi"}}) {
    std::vector<std::string> argv{"--catalog", kCatalog, "--object", "denkmit_m"};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = run_to_end(kSim, argv);
    EXPECT_EQ(r.exit_code, 1) << args[0];
    EXPECT_NE(r.err.find(args[0] + ": must be one of"), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace palpa::sim
