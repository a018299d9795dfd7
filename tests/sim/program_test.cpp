// The palpa-sim program as palpad sees it: started as a process, its endpoints.json and
// palpad.yaml, each device answered through the project's own drivers, several simulators side by
// side, SIGTERM, and the errors of a bad command line.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "drivers/fri/client_session.hpp"
#include "drivers/tactile/calibration.hpp"
#include "drivers/tactile/finger.hpp"
#include "drivers/tactile/link.hpp"
#include "drivers/tactile/lockstep_session.hpp"
#include "drivers/wsg50/session.hpp"
#include "estimation/pose_set.hpp"
#include "estimation/trace.hpp"
#include "palpa/asio.hpp"
#include "tests/common/run_until.hpp"
#include "tools/sim/sim_process.hpp"
#include "tools/sim/world/catalog.hpp"

namespace palpa::sim {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kSim = std::string(PALPA_BINARY_DIR) + "/tools/sim/palpa-sim";
// PALPA_PALPAD names another palpad binary (e.g. a release build's).
const std::string kPalpad = std::getenv("PALPA_PALPAD") != nullptr
                                ? std::getenv("PALPA_PALPAD")
                                : std::string(PALPA_BINARY_DIR) + "/daemon/palpad";
const std::string kCatalog = std::string(PALPA_SOURCE_DIR) + "/config/catalog.yaml";

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "palpa-sim-test.XXXXXX").string();
    if (::mkdtemp(t.data()) == nullptr) {
      throw std::runtime_error("mkdtemp failed");
    }
    path = t;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// A running simulator in its own runtime folder.
struct Sim {
  TempDir dir;
  std::unique_ptr<SimProcess> process;
  nlohmann::json endpoints;

  explicit Sim(const std::string& object = "denkmit_m", double speed = 1.0) {
    process = std::make_unique<SimProcess>(
        kSim, std::vector<std::string>{"--catalog", kCatalog, "--object", object, "--seed", "7",
                                       "--speed", std::to_string(speed), "--runtime-dir",
                                       (dir.path / "rt").string()});
    const auto ready = process->wait_ready(20s);
    if (!ready) {
      throw std::runtime_error("palpa-sim not ready: " + process->err());
    }
    if (fs::path(*ready) != dir.path / "rt") {
      throw std::runtime_error("ready line names " + *ready);
    }
    endpoints = SimProcess::read_json((dir.path / "rt" / "endpoints.json").string());
  }
  fs::path rt() const { return dir.path / "rt"; }
};

using palpa::test::run_until;  // tests/common/run_until.hpp

TEST(SimProgram, WritesEndpointsAndAPalpadConfigurationPalpadAccepts) {
  Sim sim;
  const auto& e = sim.endpoints;
  EXPECT_EQ(e["fri"]["host"], "127.0.0.2");
  EXPECT_EQ(e["fri"]["client_host"], "127.0.0.1");
  EXPECT_EQ(e["fri"]["port"], e["fri"]["client_port"]);  // protocols.md §5: the client's own port
  EXPECT_EQ(e["gripper"]["host"], "127.0.0.1");
  ASSERT_EQ(e["fingers"].size(), 2U);
  for (const auto& f : e["fingers"]) {
    EXPECT_EQ(f["host"], "127.0.0.1");
    EXPECT_GT(f["port"].get<int>(), 0);
    EXPECT_TRUE(fs::exists(f["pty"].get<std::string>())) << f["pty"];
    EXPECT_TRUE(fs::exists(f["calibration"]["file"].get<std::string>()));
  }
  EXPECT_EQ(e["fingers"][0]["calibration"]["file"],
            (fs::path(PALPA_SOURCE_DIR) / "config/fingers/sim1/K_sim1.txt").string());
  EXPECT_EQ(e["fingers"][1]["calibration"]["model"], "network");

  // palpad.yaml: the chosen ports, the runtime folder, absolute calibration paths, the world's
  // tool.
  const YAML::Node y = YAML::LoadFile((sim.rt() / "palpad.yaml").string());
  EXPECT_EQ(y["api"]["socket"].as<std::string>(), (sim.rt() / "palpad.sock").string());
  EXPECT_EQ(y["fri"]["port"].as<int>(), e["fri"]["port"].get<int>());
  EXPECT_EQ(y["fri"]["local_address"].as<std::string>(), "127.0.0.1");
  EXPECT_EQ(y["fri"]["controller_address"].as<std::string>(), "127.0.0.2");
  EXPECT_EQ(y["gripper"]["port"].as<int>(), e["gripper"]["port"].get<int>());
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(y["fingers"][i]["transport"].as<std::string>(), "tcp");
    EXPECT_EQ(y["fingers"][i]["port"].as<int>(), e["fingers"][i]["port"].get<int>());
    EXPECT_EQ(y["fingers"][i]["calibration"]["file"].as<std::string>(),
              e["fingers"][i]["calibration"]["file"].get<std::string>());
  }
  EXPECT_EQ(y["store"]["database"].as<std::string>(), (sim.rt() / "palpa.db").string());
  EXPECT_EQ(y["store"]["capture_dir"].as<std::string>(), (sim.rt() / "captures").string());
  EXPECT_EQ(y["tool"]["R_f_g"].as<std::vector<double>>(),
            (std::vector<double>{0, 0, 1, -1, 0, 0, 0, -1, 0}));
  EXPECT_DOUBLE_EQ(y["tool"]["d_offset"].as<double>(), -0.008);

  // truth.json: the catalog's object as simulated.
  const nlohmann::json truth = SimProcess::read_json((sim.rt() / "truth.json").string());
  EXPECT_EQ(truth["object"], e["object"]);
  EXPECT_DOUBLE_EQ(truth["mass"].get<double>(), 0.2802);
  EXPECT_EQ(truth["com"], (nlohmann::json{0.0064, 0.0035, 0.0016}));
  EXPECT_EQ(truth["stiffness"]["model"], "linear");
  EXPECT_DOUBLE_EQ(truth["stiffness"]["k"].get<double>(), 3418.0);
  EXPECT_DOUBLE_EQ(truth["mu_s"].get<double>(), 0.82);
  EXPECT_DOUBLE_EQ(truth["mu_k"].get<double>(), 0.66);

  ASSERT_TRUE(fs::exists(kPalpad)) << "build palpad first: " << kPalpad;
  const auto check = run_to_end(kPalpad, {"--check-config", (sim.rt() / "palpad.yaml").string()});
  EXPECT_EQ(check.exit_code, 0) << check.err;

  EXPECT_EQ(sim.process->terminate(10s), 0) << sim.process->err();
  EXPECT_FALSE(fs::exists(sim.rt() / "endpoints.json"));  // gone with the simulator
}

struct FriRecorder final : fri::ExplorerHook {
  fri::JointArray start{};
  std::optional<fri::JointArray> measured;
  std::optional<double> first_active_time;
  bool active = false;
  bool timestamps_increase = true;
  double last_timestamp = -1.0;
  std::uint64_t messages = 0;
  std::array<std::uint64_t, 5> per_state{};  // messages per session state, for failure messages
  double commanded_offset = 0.0;             // rad on joint 1 from where commanding started

  std::optional<fri::JointArray> on_cycle(const fri::RobotState& s) noexcept override {
    ++messages;
    ++per_state[static_cast<std::size_t>(s.session_state) % per_state.size()];
    if (s.message.timestamp) {
      const double t = s.message.timestamp->sec + 1e-9 * s.message.timestamp->nanosec;
      if (t < last_timestamp) {
        timestamps_increase = false;
      }
      last_timestamp = t;
    }
    if (s.message.measured_joint_position) {
      measured = *s.message.measured_joint_position;
    }
    if (s.session_state != fri::SessionState::kCommandingActive || !measured) {
      return std::nullopt;
    }
    if (!active) {
      active = true;
      start = *measured;
    }
    // Towards start + offset on joint 1 in steps of 1 mrad from where the arm is (well inside the
    // guard's 0.5 rad/s), so that a session the controller restarts goes on from there.
    fri::JointArray q = *measured;
    q[0] += std::clamp(start[0] + commanded_offset - q[0], -0.001, 0.001);
    return q;
  }
};

// Slower than real time, so that the sanitizer build on a busy machine still answers the controller
// in time (the deadline scales with the speed) and the world keeps up.
constexpr double kDeviceSpeed = 0.25;

TEST(SimProgram, EveryDeviceAnswersThroughTheProjectsDrivers) {
  Sim sim("denkmit_m", kDeviceSpeed);
  const auto& e = sim.endpoints;
  auto catalog = load_catalog(kCatalog);
  ASSERT_TRUE(catalog) << catalog.error().message;
  auto object = catalog->object("denkmit_m");
  ASSERT_TRUE(object);
  asio::io_context io;

  // FRI: the client binds 127.0.0.1 with the port of endpoints.json and takes datagrams only from
  // the controller's address and that same port.
  FriRecorder hook;
  fri::ClientConfig fc;
  fc.local = {asio::ip::make_address("127.0.0.1"), e["fri"]["port"].get<std::uint16_t>()};
  fc.controller_address = asio::ip::make_address("127.0.0.2");
  // The period the simulator sends with, as endpoints.json says (the guard refuses any other).
  fc.send_period_ms = e["fri"]["send_period_ms"].get<std::uint32_t>();
  fri::ClientSession client(io, fc, hook);
  client.start();

  // WSG 50 over TCP.
  wsg50::SessionConfig wc;
  wc.transport =
      transport::TcpOptions{"127.0.0.1", e["gripper"]["port"].get<std::uint16_t>(), true};
  wsg50::Session gripper(io, wc);
  gripper.start();

  // Both fingertips over TCP, with the calibration files palpad.yaml names.
  std::vector<std::shared_ptr<tactile::TactileFinger>> fingers;
  std::vector<std::shared_ptr<tactile::LockstepSession>> sessions;
  for (const auto& f : e["fingers"]) {
    const auto format = f["calibration"]["model"] == "linear"
                            ? tactile::CalibrationFormat::kLinear
                            : tactile::CalibrationFormat::kNetwork;
    auto calibration =
        tactile::load_calibration(f["calibration"]["file"].get<std::string>(), format);
    ASSERT_TRUE(calibration) << calibration.error().message;
    tactile::FingerOptions fo;
    fo.name = f["name"].get<std::string>();
    fo.fault_after = 2s;  // the sanitizer build is slow
    auto finger = tactile::TactileFinger::create(
        io, std::shared_ptr<const tactile::Calibration>(std::move(*calibration)), fo);
    tactile::LockstepOptions lo;
    lo.rate = 200.0;
    lo.frame_deadline = 200ms;
    lo.handshake_deadline = 200ms;
    auto session = tactile::LockstepSession::create(
        io, finger,
        std::make_unique<tactile::TcpFingerLink>(io, "127.0.0.1", f["port"].get<std::uint16_t>()),
        lo);
    session->start();
    fingers.push_back(finger);
    sessions.push_back(session);
  }

  // The controller reaches COMMANDING_ACTIVE by itself once the client answers (docs/sim.md), and a
  // commanded move of joint 1 shows in the measured joints.
  ASSERT_TRUE(run_until(
      io, [&] { return hook.active; }, 15s))
      << "messages " << hook.messages << " per state " << hook.per_state[0] << " "
      << hook.per_state[1] << " " << hook.per_state[2] << " " << hook.per_state[3] << " "
      << hook.per_state[4] << "; cycles " << client.stats().cycles << " idle "
      << client.stats().idle_cycles << " datagrams " << client.stats().datagrams << " foreign "
      << client.stats().foreign_datagrams << " replies " << client.stats().replies;
  EXPECT_GT(hook.messages, 0U);
  hook.commanded_offset = 0.05;
  ASSERT_TRUE(run_until(
      io, [&] { return hook.measured && (*hook.measured)[0] - hook.start[0] > 0.045; }, 10s))
      << "joint 1 at " << (*hook.measured)[0] - hook.start[0];
  EXPECT_TRUE(hook.timestamps_increase);
  // The timestamps carry the world's time since the simulator started, not the epoch.
  EXPECT_GT(hook.last_timestamp, 0.0);
  EXPECT_LT(hook.last_timestamp, 600.0);

  // The gripper: connected, homing and a grasp answered with their final status.
  ASSERT_TRUE(run_until(
      io, [&] { return gripper.connection_state() == wsg50::ConnectionState::kConnected; }, 10s));
  std::optional<bool> homed;
  std::string homing_error;
  gripper.homing([&](const wsg50::GripperResult<void>& r) {
    homed = r.ok();
    if (!r) {
      homing_error = r.error().describe();
    }
  });
  ASSERT_TRUE(run_until(
      io, [&] { return homed.has_value(); }, 15s));
  ASSERT_TRUE(*homed) << homing_error << "\npalpa-sim: " << sim.process->err();

  // The fingers de-biased in free air before the grasp.
  ASSERT_TRUE(run_until(
      io,
      [&] {
        return fingers[0]->state() == tactile::FingerState::kOk &&
               fingers[1]->state() == tactile::FingerState::kOk;
      },
      10s))
      << fingers[0]->fault_reason() << " / " << fingers[1]->fault_reason();
  for (const auto& f : fingers) {
    EXPECT_LT(f->latest().sample.wrench.head<3>().norm(), 0.3) << f->name();  // noise only
  }

  constexpr double kGrip = 8.0;
  std::optional<bool> grasped;
  gripper.grasp(object->width, 0.1, kGrip,
                [&](const wsg50::GripperResult<void>& r) { grasped = r.ok(); });
  ASSERT_TRUE(run_until(
      io, [&] { return grasped.has_value(); }, 15s));
  EXPECT_TRUE(*grasped);
  run_until(
      io, [] { return false; }, 800ms);  // the force loop settles (20 ms time constant)
  // The grip is Fz = −f on both sensors (physics.md §1), the world's wrench through the 25-taxel
  // forward model and the calibration files: within noise, crosstalk (≤ 3 % of Fz) and
  // quantisation.
  EXPECT_NEAR(gripper.state().force.value, kGrip, 0.5);
  for (const auto& f : fingers) {
    const auto& w = f->latest().sample.wrench;
    EXPECT_TRUE(f->latest().valid) << f->name();
    EXPECT_NEAR(w(2), -kGrip, 0.4) << f->name();
    EXPECT_LT(std::hypot(w(0), w(1)), 0.6) << f->name();
    EXPECT_GT(f->stats().wrenches, 10U);
    // A bad frame only after an exchange that timed out (late bytes of a busy machine), never
    // otherwise.
    EXPECT_LE(f->stats().bad_frames, f->stats().timeouts + f->stats().short_reads) << f->name();
  }

  for (auto& s : sessions) {
    s->stop();
  }
  client.stop();
  bool shut = false;
  gripper.shutdown([&] { shut = true; });
  run_until(
      io, [&] { return shut; }, 2s);
  EXPECT_EQ(sim.process->terminate(10s), 0) << sim.process->err();
}

TEST(SimProgram, FingertipAnswersOnItsPseudoTerminal) {
  Sim sim;
  const std::string pty = sim.endpoints["fingers"][0]["pty"].get<std::string>();
  const int fd = ::open(pty.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
  ASSERT_GE(fd, 0) << pty;
  termios t{};
  ASSERT_EQ(::tcgetattr(fd, &t), 0);
  ::cfmakeraw(&t);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 20;  // 2 s per read
  ASSERT_EQ(::tcsetattr(fd, TCSANOW, &t), 0);
  const char z = 'z';
  ASSERT_EQ(::write(fd, &z, 1), 1);
  char x = 0;
  ASSERT_EQ(::read(fd, &x, 1), 1);
  EXPECT_EQ(x, 'x');
  const char a = 'a';
  ASSERT_EQ(::write(fd, &a, 1), 1);
  std::array<std::uint8_t, 50> frame{};
  std::size_t got = 0;
  while (got < frame.size()) {
    const ssize_t n = ::read(fd, frame.data() + got, frame.size() - got);
    ASSERT_GT(n, 0) << "after " << got << " bytes";
    got += static_cast<std::size_t>(n);
  }
  // 12-bit counts, little-endian, the high byte's upper nibble zero (§2.3).
  for (std::size_t k = 1; k < frame.size(); k += 2) {
    EXPECT_EQ(frame[k] & 0xF0, 0) << k;
  }
  ::close(fd);
  EXPECT_EQ(sim.process->terminate(10s), 0) << sim.process->err();
}

TEST(SimProgram, TwoSimulatorsSideBySideShareNoPort) {
  Sim first;
  Sim second("balea", 0.5);
  std::set<int> tcp;
  for (const Sim* s : {&first, &second}) {
    tcp.insert(s->endpoints["gripper"]["port"].get<int>());
    for (const auto& f : s->endpoints["fingers"]) {
      tcp.insert(f["port"].get<int>());
    }
  }
  EXPECT_EQ(tcp.size(), 6U);
  EXPECT_NE(first.endpoints["fri"]["port"], second.endpoints["fri"]["port"]);
  EXPECT_NE(first.endpoints["fingers"][0]["pty"], second.endpoints["fingers"][0]["pty"]);
  EXPECT_EQ(second.endpoints["object"], "balea");
  EXPECT_EQ(first.process->terminate(10s), 0) << first.process->err();
  EXPECT_EQ(second.process->terminate(10s), 0) << second.process->err();
}

TEST(SimProgram, BadCommandLinesFailWithAMessage) {
  TempDir dir;
  const std::string rt = (dir.path / "rt").string();
  auto r =
      run_to_end(kSim, {"--catalog", kCatalog, "--object", "no_such_object", "--runtime-dir", rt});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("no_such_object"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("denkmit_m"), std::string::npos) << r.err;  // the names the catalog has

  r = run_to_end(kSim, {"--catalog", (dir.path / "missing.yaml").string(), "--object", "denkmit_m",
                        "--runtime-dir", rt});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos) << r.err;

  {
    std::ofstream bad(dir.path / "bad.yaml");
    bad << "version: 1\npad: {k: 5.3e6, n: 2.0, shear_stiffness: 2500\nobjects: []\n";
  }
  r = run_to_end(kSim, {"--catalog", (dir.path / "bad.yaml").string(), "--object", "denkmit_m",
                        "--runtime-dir", rt});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("bad.yaml"), std::string::npos) << r.err;

  for (const char* speed : {"0", "-2", "nan", "inf", "fast"}) {
    r = run_to_end(kSim, {"--catalog", kCatalog, "--object", "denkmit_m", "--speed", speed,
                          "--runtime-dir", rt});
    EXPECT_NE(r.exit_code, 0) << speed;
    EXPECT_NE(r.err.find("--speed"), std::string::npos) << speed << ": " << r.err;
  }

  r = run_to_end(
      kSim, {"--catalog", kCatalog, "--object", "denkmit_m", "--runtime-dir", "/proc/palpa-sim"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("/proc/palpa-sim"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(fs::path(rt) / "endpoints.json"));

  r = run_to_end(kSim, {"--object", "denkmit_m"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--catalog"), std::string::npos) << r.err;

  r = run_to_end(kSim, {"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--catalog", "--object", "--seed", "--speed", "--runtime-dir",
                             "--record-trace", "--poses"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  }
}

// --record-trace FILE: no endpoints, a palpa-trace and its truth beside it (docs/sim.md), for
// `palpactl estimate FILE`.
TEST(SimProgram, RecordTraceWritesATraceAndItsTruth) {
  TempDir dir;
  const fs::path file = dir.path / "box_1.sim.s7.jsonl";
  // A hang guard: the world's Eigen code runs unoptimised in the sanitizer build (a recording took
  // over 20 s there).
  auto r = run_to_end(
      kSim,
      {"--catalog", kCatalog, "--object", "box_1", "--seed", "7", "--record-trace", file.string()},
      std::chrono::seconds(300));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(file.string()), std::string::npos) << r.out;
  std::ifstream in(file);
  auto trace = estimation::read_trace(in);
  ASSERT_TRUE(trace.ok()) << trace.error().message;
  EXPECT_EQ(trace->header.label, "box_1");
  ASSERT_TRUE(trace->header.pad.has_value());
  EXPECT_GT(trace->samples.size(), 3000u);
  std::ifstream truth_in(dir.path / "box_1.sim.s7.truth.json");
  const auto truth = nlohmann::json::parse(truth_in);
  EXPECT_DOUBLE_EQ(truth["mass"].get<double>(), 0.215);
  EXPECT_EQ(truth["stiffness"]["model"], "linear");
  EXPECT_EQ(truth["seed"], 7);
  EXPECT_EQ(truth["sensors"].size(), 2u);
  EXPECT_FALSE(fs::exists(dir.path / "endpoints.json"));

  r = run_to_end(kSim, {"--catalog", kCatalog, "--object", "box_1", "--record-trace",
                        "/proc/palpa-sim.jsonl"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("palpa-sim: cannot write /proc/palpa-sim.jsonl"), std::string::npos)
      << r.err;
}

// --record-trace FILE --poses thesis: the thesis's 0–10° poses (pose_set.hpp), said in the truth;
// --poses is refused with another value or without --record-trace.
TEST(SimProgram, RecordTraceWithTheThesisPoses) {
  TempDir dir;
  const fs::path file = dir.path / "finish.thesis.s9.jsonl";
  auto r = run_to_end(kSim,
                      {"--catalog", kCatalog, "--object", "finish", "--seed", "9", "--record-trace",
                       file.string(), "--poses", "thesis"},
                      std::chrono::seconds(300));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(file);
  auto trace = estimation::read_trace(in);
  ASSERT_TRUE(trace.ok()) << trace.error().message;
  EXPECT_EQ(estimation::pose_set_of(*trace), estimation::PoseSet::kThesis);
  std::ifstream truth_in(dir.path / "finish.thesis.s9.truth.json");
  EXPECT_EQ(nlohmann::json::parse(truth_in)["pose_set"], "thesis");

  r = run_to_end(kSim, {"--catalog", kCatalog, "--object", "finish", "--record-trace",
                        file.string(), "--poses", "cross"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--poses: must be one of palpa|thesis, got \"cross\""), std::string::npos)
      << r.err;
  r = run_to_end(kSim, {"--catalog", kCatalog, "--object", "finish", "--runtime-dir",
                        (dir.path / "rt").string(), "--poses", "thesis"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--poses: only with --record-trace"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path / "rt" / "endpoints.json"));
}

}  // namespace
}  // namespace palpa::sim
