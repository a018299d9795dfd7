// palpa-sim: the simulated cell (interfaces.md, palpa-sim; docs/sim.md). One physical world behind
// the KUKA FRI controller (UDP), the WSG 50 (TCP, UDP or a pty as its serial line) and the two
// fingertip sensors (a pty and TCP each, or on the gripper's finger ports, read through its
// script), all on loopback and on the world's clock. Once every endpoint listens it writes
// DIR/endpoints.json, DIR/palpad.yaml and DIR/truth.json (the simulated object's properties) and
// prints "palpa-sim ready: DIR"; the operator's hands take requests on the control socket
// (tools/sim/operator/, `palpa-sim operator`). With --record-trace FILE it serves nothing: it runs
// the scripted exploration of the world (trace_recorder.hpp), writes it as a palpa-trace with its
// truth beside it and exits.
#include <yaml-cpp/yaml.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/tactile/calibration.hpp"
#include "palpa/asio.hpp"
#include "palpa/errno_text.hpp"
#include "palpa/memory_lock.hpp"
#include "palpa/program_main.hpp"
#include "palpa/result.hpp"
#include "tools/sim/fri/controller_emulator.hpp"
#include "tools/sim/fri/controller_endpoints.hpp"
#include "tools/sim/fri/fault_injection.hpp"
#include "tools/sim/fri/lockstep_input_gate.hpp"
#include "tools/sim/operator/control_server.hpp"
#include "tools/sim/operator/hands.hpp"
#include "tools/sim/operator/requests.hpp"
#include "tools/sim/operator/verb.hpp"
#include "tools/sim/tactile/finger_emulator.hpp"
#include "tools/sim/world/catalog.hpp"
#include "tools/sim/world/trace_recorder.hpp"
#include "tools/sim/world/world.hpp"
#include "tools/sim/world/world_driver.hpp"
#include "tools/sim/world/world_tactile_adapter.hpp"
#include "tools/sim/world/wsg_finger_adapter.hpp"
#include "tools/sim/wsg50/emulator.hpp"

#ifndef PALPA_SIM_DEFAULT_CONFIG
#define PALPA_SIM_DEFAULT_CONFIG "config/sim.yaml"
#endif
// The installed sim.yaml, relative to the installed palpa-sim's folder (cmake/Packaging.cmake).
#ifndef PALPA_SIM_INSTALLED_CONFIG
#define PALPA_SIM_INSTALLED_CONFIG "../share/palpa/sim.yaml"
#endif

namespace fs = std::filesystem;
namespace pf = palpa::fri;
namespace asio = palpa::asio;
using palpa::error_code;
using palpa::fail;
using palpa::Result;
using palpa::Status;

namespace {

// Where palpad finds the gripper and the fingertips (the FRI endpoints: controller_endpoints.hpp).
constexpr const char* kClientAddress = "127.0.0.1";
constexpr double kMaxSpeed = 1000.0;
constexpr std::size_t kMaxSocketPath = 107;  // sun_path minus the terminating NUL

struct Options {
  std::string catalog;
  std::string object;
  std::uint64_t seed = 1;
  double speed = 1.0;
  bool speed_given = false;  // --speed on the command line: with --lockstep, the pace's cap
  bool poses_given = false;  // --poses on the command line: only with --record-trace
  bool lockstep = false;     // the world moves one FRI period per answered message (docs/sim.md)
  // Lockstep: the world starts once the client has set up the gripper and both fingertips.
  bool start_with_devices = false;
  std::string runtime_dir;
  std::string config;           // default_config() unless --config
  std::string record_trace;     // FILE: record an exploration of the world instead of serving
  std::string poses = "palpa";  // --record-trace's rotate poses: palpa or thesis (kPoseSets)
  std::string fri_fault;  // KIND: the controller's test fault (tools/sim/fri/fault_injection.hpp)
  std::string fri_endpoint = "loopback";  // controller_endpoints.hpp
  std::uint16_t fri_port = 0;             // the client's FRI port P; 0: a free one
  std::string control;  // the operator's control socket; default DIR/operator.sock
  // The links palpad.yaml names (palpad's gripper.transport, fingers[i].transport): see
  // kGripperTransports, kFingerTransports.
  std::string gripper_transport = "tcp";
  std::string finger_transport = "tcp";
};

// What palpa-sim serves of palpad's gripper.transport and fingers[i].transport (CAN is not
// emulated). The values are palpad's own configuration words.
constexpr std::array<std::string_view, 3> kGripperTransports{"tcp", "udp", "serial"};
constexpr std::array<std::string_view, 3> kFingerTransports{"tcp", "serial", "wsg_script"};
// --record-trace's rotate poses (RecordingPlan::poses, estimation/pose_set.hpp).
constexpr std::array<std::string_view, 2> kPoseSets{"palpa", "thesis"};

template <std::size_t N>
bool one_of(const std::array<std::string_view, N>& words, const std::string& word) {
  return std::find(words.begin(), words.end(), word) != words.end();
}

template <std::size_t N>
std::string listed(const std::array<std::string_view, N>& words) {
  std::string out;
  for (const std::string_view w : words) {
    out += (out.empty() ? "" : "|") + std::string(w);
  }
  return out;
}

// The gripper's endpoint as palpad.yaml and endpoints.json name it.
struct GripperEndpoint {
  std::string transport;
  std::uint16_t port = 0;        // tcp, udp: the gripper's
  std::uint16_t local_port = 0;  // udp: the one palpad binds (free when palpa-sim started)
  std::string pty;               // serial: DIR/gripper.pty
  std::string pty_device;        // serial: the pty's slave
};

// A UDP port free on every address now, for palpad to bind as gripper.local_port (it binds
// 0.0.0.0, and the configuration has no "any port"): the OS's choice, released at once.
Result<std::uint16_t> free_udp_port(asio::io_context& io) {
  error_code ec;
  asio::ip::udp::socket probe(io);
  probe.open(asio::ip::udp::v4(), ec);
  if (!ec) {
    probe.bind({asio::ip::address_v4::any(), 0}, ec);
  }
  const auto port = ec ? std::uint16_t{0} : probe.local_endpoint(ec).port();
  if (ec) {
    return fail("no free UDP port for palpad's gripper.local_port: " + ec.message());
  }
  return port;
}

// Without --config: the installed sim.yaml beside the installed palpa-sim (the Debian package's
// /usr/share/palpa/sim.yaml for /usr/bin/palpa-sim, or wherever the package was unpacked), else the
// source tree's config/sim.yaml, for the palpa-sim of a build tree (tools/demo, the tests).
std::string default_config() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = (self.parent_path() / PALPA_SIM_INSTALLED_CONFIG).lexically_normal();
    if (fs::is_regular_file(installed, ec)) {
      return installed.string();
    }
  }
  return PALPA_SIM_DEFAULT_CONFIG;
}

// What palpa-sim takes from the palpad configuration it starts from (config/sim.yaml).
struct FingerSetup {
  std::string name;
  std::string model;     // "linear" or "network"
  fs::path calibration;  // absolute
};

struct SimSetup {
  YAML::Node root;
  std::uint32_t send_period_ms = 5;
  pf::Version version = pf::Version::k1;
  std::array<FingerSetup, 2> fingers;
};

std::string yaml_error(const std::string& file, const YAML::Exception& e) {
  if (e.mark.is_null()) {
    return file + ": " + e.msg;
  }
  return file + ": line " + std::to_string(e.mark.line + 1) + ", column " +
         std::to_string(e.mark.column + 1) + ": " + e.msg;
}

Result<SimSetup> load_setup(const std::string& file) {
  SimSetup s;
  try {
    s.root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    return fail(file + ": cannot read: " + palpa::errno_text(errno));
  } catch (const YAML::Exception& e) {
    return fail(yaml_error(file, e));
  }
  const fs::path base = fs::absolute(fs::path(file)).parent_path();
  try {
    if (!s.root.IsMap()) {
      return fail(file + ": not a YAML mapping");
    }
    const YAML::Node fri = s.root["fri"];
    if (!fri || !fri.IsMap()) {
      return fail(file + ": fri: required");
    }
    if (fri["send_period_ms"]) {
      const auto period = fri["send_period_ms"].as<std::int64_t>();
      // The emulated controller supports 1 … 10 ms (the client accepts up to 100).
      if (period < 1 || period > 10) {
        return fail(file + ": fri.send_period_ms: palpa-sim's controller supports 1..10, got " +
                    std::to_string(period));
      }
      s.send_period_ms = static_cast<std::uint32_t>(period);
    }
    if (fri["framing"]) {
      const auto framing = fri["framing"].as<std::string>();
      if (framing == "1.x") {
        s.version = pf::Version::k1;
      } else if (framing == "2.7") {
        s.version = pf::Version::k2_7;
      } else {
        return fail(file + ": fri.framing: must be \"1.x\" or \"2.7\", got \"" + framing + "\"");
      }
    }
    const YAML::Node fingers = s.root["fingers"];
    if (!fingers || !fingers.IsSequence() || fingers.size() != 2) {
      return fail(file + ": fingers: must list exactly 2");
    }
    for (std::size_t i = 0; i < 2; ++i) {
      const std::string where = file + ": fingers[" + std::to_string(i) + "]";
      const YAML::Node f = fingers[i];
      FingerSetup& out = s.fingers[i];
      out.name = f["name"] ? f["name"].as<std::string>() : "finger" + std::to_string(i + 1);
      const YAML::Node cal = f["calibration"];
      if (!cal || !cal["file"]) {
        return fail(where + ".calibration.file: required");
      }
      out.model = cal["model"] ? cal["model"].as<std::string>() : "network";
      if (out.model != "linear" && out.model != "network") {
        return fail(where + ".calibration.model: must be linear or network, got " + out.model);
      }
      fs::path p = cal["file"].as<std::string>();
      out.calibration = (p.is_absolute() ? p : base / p).lexically_normal();
    }
  } catch (const YAML::Exception& e) {
    return fail(yaml_error(file, e));
  }
  return s;
}

// A fresh folder under $XDG_RUNTIME_DIR (or /tmp), or the given one, created if missing; checked
// writable and short enough for the socket path.
Result<fs::path> prepare_runtime_dir(const std::string& requested) {
  fs::path dir;
  if (requested.empty()) {
    // read at start, before palpa-sim starts a thread.
    // NOLINTNEXTLINE(concurrency-mt-unsafe)
    const char* xdg = std::getenv("XDG_RUNTIME_DIR");
    const fs::path parent =
        xdg != nullptr && *xdg != '\0' && fs::is_directory(xdg) ? fs::path(xdg) : fs::path("/tmp");
    std::string templ = (parent / "palpa-sim.XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) {
      return fail("runtime dir: cannot create a folder in " + parent.string() + ": " +
                  palpa::errno_text(errno));
    }
    dir = templ;
  } else {
    dir = fs::absolute(requested).lexically_normal();
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
      return fail("runtime dir " + dir.string() + ": cannot create: " + ec.message());
    }
    if (!fs::is_directory(dir)) {
      return fail("runtime dir " + dir.string() + ": not a directory");
    }
  }
  const fs::path probe = dir / ".palpa-sim-probe";
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) {
    return fail("runtime dir " + dir.string() + ": not writable: " + palpa::errno_text(errno));
  }
  ::close(fd);
  ::unlink(probe.c_str());
  if ((dir / "palpad.sock").string().size() > kMaxSocketPath) {
    return fail("runtime dir " + dir.string() + ": too long for the socket path (at most " +
                std::to_string(kMaxSocketPath) + " bytes with /palpad.sock)");
  }
  return dir;
}

// Written beside and renamed over, so that a reader never sees half a file.
Status write_file(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      return fail("cannot write " + tmp.string());
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    return fail("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
  }
  return {};
}

std::string format_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string palpad_yaml(SimSetup setup, const fs::path& dir,
                        const palpa::sim::fri::StartedController& fri_endpoints,
                        const GripperEndpoint& wsg,
                        const std::array<std::uint16_t, 2>& finger_ports,
                        const std::array<std::string, 2>& finger_ptys,
                        const palpa::sim::WorldConfig& world, const Options& options) {
  YAML::Node root = YAML::Clone(setup.root);
  root["api"]["socket"] = (dir / "palpad.sock").string();
  YAML::Node fri = root["fri"];
  fri["local_address"] = fri_endpoints.client_bind;
  fri["port"] = fri_endpoints.client.port();
  fri["controller_address"] = fri_endpoints.controller.address().to_string();
  if (fri_endpoints.controller.port() != fri_endpoints.client.port()) {
    fri["controller_port"] = fri_endpoints.controller.port();
  }
  YAML::Node gripper = root["gripper"];
  // The link's keys together, transport first (a capture's configuration is edited as one block,
  // tests/replay).
  for (const char* key : {"transport", "host", "port", "local_port", "device", "baud", "can"}) {
    gripper.remove(key);
  }
  gripper["transport"] = wsg.transport;
  if (wsg.transport == "serial") {
    gripper["device"] = wsg.pty;  // a pty takes any baud rate: palpad's default stands
  } else {
    gripper["host"] = kClientAddress;
    gripper["port"] = wsg.port;
    if (wsg.transport == "udp") {
      gripper["local_port"] = wsg.local_port;
    }
  }
  for (std::size_t i = 0; i < 2; ++i) {
    YAML::Node f = root["fingers"][i];
    f["name"] = setup.fingers[i].name;
    for (const char* key : {"device", "baud", "host", "port", "script_finger"}) {
      f.remove(key);
    }
    f["transport"] = options.finger_transport;
    if (options.finger_transport == "tcp") {
      f["host"] = kClientAddress;
      f["port"] = finger_ports[i];
    } else if (options.finger_transport == "serial") {
      f["device"] = finger_ptys[i];  // palpad's default baud: a pty takes any
    } else {
      f["script_finger"] = i;  // finger i on the gripper's finger port i (two-port script)
    }
    f["calibration"]["model"] = setup.fingers[i].model;
    f["calibration"]["file"] = setup.fingers[i].calibration.string();
  }
  // The tool of the simulated arm: palpad's frames must be the world's (physics.md §1, §6).
  YAML::Node rotation(YAML::NodeType::Sequence);
  rotation.SetStyle(YAML::EmitterStyle::Flow);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      rotation.push_back(world.rotation_flange_grasp(r, c));
    }
  }
  root["tool"]["R_f_g"] = rotation;
  root["tool"]["d_offset"] = format_number(world.d_offset);  // -0.008, not its 17 digits
  root["store"]["database"] = (dir / "palpa.db").string();
  root["store"]["capture_dir"] = (dir / "captures").string();

  YAML::Emitter out;
  out << YAML::Comment("Written by palpa-sim for this simulator (object " + options.object +
                       ", seed " + std::to_string(options.seed) + ", speed " +
                       format_number(options.speed) + "), from " +
                       fs::absolute(options.config).lexically_normal().string() + ".");
  out << YAML::Newline << root;
  return std::string(out.c_str()) + "\n";
}

// The simulated object's properties, for a person or a test to hold the estimates against
// (DIR/truth.json; beside a recorded trace, the "Ground truth" of trace-v1.md).
nlohmann::json truth_json(const palpa::sim::WorldConfig& config, std::uint64_t seed) {
  const palpa::sim::ObjectSpec& object = config.object;
  const bool rigid = object.stiffness.kind == palpa::sim::StiffnessKind::kRigid;
  return {{"object", object.name},
          {"seed", seed},
          {"mass", object.mass},
          {"com", object.com},
          {"width", object.width},
          {"stiffness",
           {{"model", rigid                                                         ? "rigid"
                      : object.stiffness.kind == palpa::sim::StiffnessKind::kLinear ? "linear"
                                                                                    : "power"},
            {"k", rigid ? nlohmann::json() : nlohmann::json(object.stiffness.k)},
            {"n", rigid ? nlohmann::json() : nlohmann::json(object.stiffness.n)}}},
          {"mu_s", object.friction.mu_s},
          {"mu_k", object.friction.mu_k},
          {"sigma", object.friction.sigma},
          {"pad",
           {{"k", config.pad.k},
            {"n", config.pad.n},
            {"shear_stiffness", config.pad.shear_stiffness}}}};
}

// --record-trace FILE: the scripted exploration of a fresh world as a palpa-trace, and its truth in
// FILE's name with .jsonl (if it ends so) replaced by .truth.json, with each finger's drawn sensor
// parameters ("sensors", as in the shared truth files).
int record_trace(const Options& options, const palpa::sim::WorldConfig& config) {
  // A path that cannot be written is said at once, not after the whole recording.
  if (auto writable = write_file(options.record_trace, ""); !writable) {
    std::cerr << "palpa-sim: " << writable.error().message << std::endl;
    return 1;
  }
  palpa::sim::World world(config);
  palpa::sim::RecordingPlan plan;
  plan.poses = options.poses == "thesis" ? palpa::estimation::PoseSet::kThesis
                                         : palpa::estimation::PoseSet::kPalpa;
  auto trace = palpa::sim::record_exploration(world, plan);
  std::error_code ec;
  if (!trace) {
    std::cerr << "palpa-sim: --record-trace: " << trace.error().message << std::endl;
    fs::remove(options.record_trace, ec);  // the empty file of the check above
    return 1;
  }
  std::ostringstream text;
  if (auto written = palpa::estimation::write_trace(text, *trace); !written) {
    std::cerr << "palpa-sim: --record-trace: " << written.error().message << std::endl;
    fs::remove(options.record_trace, ec);
    return 1;
  }
  const fs::path path = options.record_trace;
  std::string stem = path.string();
  if (stem.ends_with(".jsonl")) {
    stem.resize(stem.size() - 6);
  }
  const fs::path truth_path = stem + ".truth.json";
  nlohmann::json truth = truth_json(config, options.seed);
  truth["label"] = config.object.name;
  truth["pose_set"] = std::string(palpa::estimation::pose_set_name(plan.poses));
  truth["sensors"] = nlohmann::json::array();
  for (int f = 1; f <= 2; ++f) {
    const palpa::sim::SensorParams& p = world.sensor_params(f);
    truth["sensors"].push_back({{"noise_force", p.noise_force},
                                {"noise_moment", p.noise_moment},
                                {"bias", std::vector<double>(p.bias.data(), p.bias.data() + 6)},
                                {"crosstalk_xy", {p.crosstalk_xy.x(), p.crosstalk_xy.y()}},
                                {"drift_force_per_sqrt_min", p.drift_per_sqrt_min}});
  }
  for (const auto& [file, content] :
       {std::pair{path, text.str()}, std::pair{truth_path, truth.dump(1) + "\n"}}) {
    if (auto written = write_file(file, content); !written) {
      std::cerr << "palpa-sim: " << written.error().message << std::endl;
      return 1;
    }
  }
  std::cout << "palpa-sim: recorded " << config.object.name << " (seed " << options.seed
            << "): " << trace->samples.size() << " samples, " << format_number(world.time())
            << " s of world time, in " << path.string() << "; truth in " << truth_path.string()
            << std::endl;
  return 0;
}

int run(const Options& options) {
  auto error = [](const std::string& message) {
    std::cerr << "palpa-sim: " << message << std::endl;
    return 1;
  };
  if (options.start_with_devices && !options.lockstep) {
    return error(
        "--start-with-devices: only with --lockstep (at real time the world is the clock)");
  }
  if (!one_of(kGripperTransports, options.gripper_transport)) {
    return error("--gripper-transport: must be one of " + listed(kGripperTransports) + ", got \"" +
                 options.gripper_transport + "\"");
  }
  if (!one_of(kFingerTransports, options.finger_transport)) {
    return error("--finger-transport: must be one of " + listed(kFingerTransports) + ", got \"" +
                 options.finger_transport + "\"");
  }
  if (!one_of(kPoseSets, options.poses)) {
    return error("--poses: must be one of " + listed(kPoseSets) + ", got \"" + options.poses +
                 "\"");
  }
  if (options.poses_given && options.record_trace.empty()) {
    return error(
        "--poses: only with --record-trace (a served cell's poses are palpad's: "
        "explorer.rotate_poses)");
  }
  if (!std::isfinite(options.speed) || options.speed <= 0.0 || options.speed > kMaxSpeed) {
    return error("--speed: must be a number in (0, " + std::to_string(static_cast<int>(kMaxSpeed)) +
                 "], got " + std::to_string(options.speed));
  }
  auto catalog = palpa::sim::load_catalog(options.catalog);
  if (!catalog) {
    return error(catalog.error().message);
  }
  auto world_config = palpa::sim::world_config(*catalog, options.object, options.seed);
  if (!world_config) {
    return error(world_config.error().message);
  }
  if (auto valid = palpa::sim::validate(*world_config); !valid) {
    return error(valid.error().message);
  }
  if (!options.record_trace.empty()) {
    return record_trace(options, *world_config);
  }
  auto setup = load_setup(options.config);
  if (!setup) {
    return error(setup.error().message);
  }

  // Each fingertip is read by palpad with the calibration file its palpad.yaml names; the
  // emulator's forward model is made from that same file.
  std::vector<palpa::sim::tactile::FingerModel> models;
  for (std::size_t i = 0; i < 2; ++i) {
    const FingerSetup& f = setup->fingers[i];
    const auto format = f.model == "linear" ? palpa::tactile::CalibrationFormat::kLinear
                                            : palpa::tactile::CalibrationFormat::kNetwork;
    auto calibration = palpa::tactile::load_calibration(f.calibration.string(), format);
    if (!calibration) {
      return error(calibration.error().message);
    }
    auto model = palpa::sim::forward_model_for(**calibration, options.seed * 2 + i);
    if (!model) {
      return error(f.calibration.string() + ": " + model.error().message);
    }
    models.push_back(std::move(*model));
  }

  auto dir = prepare_runtime_dir(options.runtime_dir);
  if (!dir) {
    return error(dir.error().message);
  }

  // A peer closing its end must not kill the simulator.
  std::signal(SIGPIPE, SIG_IGN);

  asio::io_context io;
  palpa::sim::World world(*world_config);
  // The world runs on the controller's clock, as the cell does (its controller is the time
  // master): every monitoring message is one send period of world time, at --speed times the wall
  // clock. A tick this process could not make on time (a loaded machine) is world time that does
  // not pass, so the arm, the object and the fingers never see the jump in the joints that a world
  // on the wall clock would see — the real controller is never late.
  double world_now = 0.0;
  auto now = [&world_now] { return world_now; };
  palpa::sim::WorldDriver driver(world, now);
  // In lockstep the gripper's motions and auto-updates run on the world's time, moved on each
  // tick; at real time (x speed) on the steady clock, as before lockstep existed (on the world's
  // time the fast slide at --speed 5 read mu_k 0.72 for 0.66: not yet understood, docs/sim.md).
  auto gripper_clock = std::make_shared<palpa::sim::SteppedClock>();
  std::shared_ptr<palpa::sim::SimClock> gripper_time = gripper_clock;
  if (!options.lockstep) {
    gripper_time = std::make_shared<palpa::sim::ScaledSteadyClock>(io, options.speed);
  }

  // FRI: the controller's joints are the world's arm; the world's time is in its timestamps; the
  // robot application opens the session and starts the overlay motion whenever it can.
  palpa::sim::fri::EmulatorConfig fri_config;
  fri_config.send_period_ms = setup->send_period_ms;
  fri_config.version = setup->version;
  fri_config.time_scale = options.speed;
  fri_config.lockstep = options.lockstep;
  fri_config.start_held = options.start_with_devices;
  if (options.lockstep && options.speed_given) {
    fri_config.lockstep_max_speed = options.speed;  // lockstep, at most this fast
  }
  for (std::size_t j = 0; j < pf::kJointCount; ++j) {
    fri_config.initial_joint_position[j] = world_config->q0(static_cast<Eigen::Index>(j));
  }
  fri_config.timestamp_clock = now;
  const double tick_seconds = 1e-3 * static_cast<double>(setup->send_period_ms);
  std::optional<palpa::sim::fri::FriFaultInjector> fault;
  if (!options.fri_fault.empty()) {
    const auto kind = palpa::sim::fri::parse_fri_fault(options.fri_fault);
    if (!kind) {
      return error("--fri-fault: must be one of " + std::string(palpa::sim::fri::kFriFaultNames) +
                   ", got \"" + options.fri_fault + "\"");
    }
    fault.emplace(*kind);
    fri_config.before_send = [&fault, &world_now](pf::MonitoringMessage& m) {
      const bool before = fault->injected_sequence().has_value();
      fault->apply(m);
      if (!before && fault->injected_sequence()) {
        std::cerr << "palpa-sim: --fri-fault injected in monitoring message "
                  << *fault->injected_sequence() << " at world time " << world_now << " s\n";
      }
    };
  }
  // In lockstep, what palpad sends the gripper is served at a tick the FRI exchange fixes
  // (fri/lockstep_input_gate.hpp); made once the controller is there.
  std::optional<palpa::sim::fri::LockstepInputGate> input_gate;
  fri_config.on_tick = [&driver, &world_now, &fault, &input_gate, gripper_clock,
                        tick_seconds](palpa::sim::fri::ControllerEmulator& controller) {
    world_now += tick_seconds;
    if (fault) {
      fault->observe(controller);
    }
    driver.sync();
    // What the gripper does until now goes out before this tick's monitoring message.
    gripper_clock->advance_to(world_now);
    if (input_gate) {
      input_gate->serve_due();  // the gripper's answers to them, too, before the message
    }
    // The cell's robot application opens the FRI session and starts the overlay motion; here that
    // happens as soon as the controller can: a session closed by bad quality is reopened, and a
    // session in MONITORING_READY (the client answers timely) goes on to COMMANDING_ACTIVE.
    if (controller.state() == pf::SessionState::kIdle) {
      controller.open_session();
    } else if (controller.state() == pf::SessionState::kMonitoringReady) {
      controller.request_motion();
    }
  };
  const auto endpoint_mode = palpa::sim::fri::parse_fri_endpoint(options.fri_endpoint);
  if (!endpoint_mode) {
    return error("--fri-endpoint: must be one of " +
                 std::string(palpa::sim::fri::kFriEndpointNames) + ", got \"" +
                 options.fri_endpoint + "\"");
  }
  palpa::sim::fri::StartedController fri_endpoints;
  try {
    auto started =
        palpa::sim::fri::start_controller(io, fri_config, *endpoint_mode, options.fri_port);
    if (!started) {
      return error("FRI controller: " + started.error().message);
    }
    fri_endpoints = std::move(*started);
  } catch (const std::exception& e) {
    return error(std::string("FRI controller: ") + e.what());
  }
  auto& controller = fri_endpoints.emulator;
  driver.set_joint_source([&controller] {
    palpa::estimation::JointVector q;
    const pf::JointArray& a = controller->joint_position();
    for (std::size_t j = 0; j < pf::kJointCount; ++j) {
      q(static_cast<Eigen::Index>(j)) = a[j];
    }
    return q;
  });

  // The fingertips: on a pty and TCP each, or plugged into the gripper's finger ports (then
  // reachable only through its script, §1.9).
  const bool on_script = options.finger_transport == "wsg_script";
  std::vector<std::shared_ptr<palpa::sim::tactile::FingerEmulator>> fingers;

  palpa::sim::Wsg50EmulatorConfig wsg_config;
  wsg_config.address = kClientAddress;
  if (options.lockstep) {
    input_gate.emplace(*controller);
    wsg_config.defer_input = [&input_gate](std::function<void()> serve) {
      input_gate->defer(std::move(serve));
    };
  }
  wsg_config.udp = options.gripper_transport == "udp";
  wsg_config.pty = options.gripper_transport == "serial";
  if (wsg_config.pty) {
    wsg_config.pty_link = (*dir / "gripper.pty").string();
  }
  if (on_script) {
    // The script reads both fingertips at its answer, with the world as it is then: the same
    // frames (sensor model, effects, world time) their own links would carry.
    wsg_config.script = palpa::sim::ScriptLayout::kTactilePorts;
    wsg_config.tactile = [&fingers] { return fingers[0]->frame_now(); };
    wsg_config.tactile_port1 = [&fingers] { return fingers[1]->frame_now(); };
  }
  palpa::sim::Wsg50Emulator gripper(
      io, wsg_config, std::make_unique<palpa::sim::WorldFingerModel>(driver), gripper_time);
  if (auto started = gripper.start(); !started) {
    return error("WSG 50: " + started.error().message);
  }
  GripperEndpoint wsg_endpoint;
  wsg_endpoint.transport = options.gripper_transport;
  wsg_endpoint.port = gripper.tcp_port();
  if (wsg_config.udp) {
    wsg_endpoint.port = gripper.udp_port();
    auto local = free_udp_port(io);
    if (!local) {
      return error(local.error().message);
    }
    wsg_endpoint.local_port = *local;
  } else if (wsg_config.pty) {
    wsg_endpoint.pty = gripper.pty_path();
    wsg_endpoint.pty_device = gripper.pty_device();
  }

  auto tactile_clock = std::make_shared<palpa::sim::WorldTactileClock>(world);
  for (std::size_t i = 0; i < 2; ++i) {
    palpa::sim::tactile::EmulatorOptions fo;
    fo.name = setup->fingers[i].name;
    fo.pty = !on_script;
    fo.pty_link = on_script ? "" : (*dir / (setup->fingers[i].name + ".pty")).string();
    fo.tcp = !on_script;
    fo.tcp_address = kClientAddress;
    auto finger = palpa::sim::tactile::FingerEmulator::create(
        io, std::move(models[i]),
        std::make_shared<palpa::sim::WorldWrenchSource>(driver, static_cast<int>(i) + 1),
        tactile_clock, fo);
    if (!finger) {
      return error(fo.name + ": " + finger.error().message);
    }
    fingers.push_back(*finger);
  }

  // --start-with-devices: the world's first tick waits until the client has set the gripper
  // homing, asked each fingertip for a frame, and then sent the gripper nothing for
  // kDevicesQuiet of wall time (the rest of its set-up: auto-updates, limits; docs/sim.md
  // "--lockstep"). Looked at every millisecond: nothing in the world moves meanwhile, so when it
  // is seen does not matter, only that it happened.
  constexpr auto kDevicesQuiet = std::chrono::milliseconds(50);
  auto gripper_heard = std::chrono::steady_clock::now();
  if (options.start_with_devices) {
    gripper.set_tap([&gripper_heard, &controller](palpa::transport::Direction d,
                                                  std::span<const std::uint8_t>,
                                                  palpa::transport::Clock::time_point) {
      if (d == palpa::transport::Direction::kReceived && controller->held()) {
        gripper_heard = std::chrono::steady_clock::now();
      }
    });
  }
  asio::steady_timer hold_timer(io);
  std::function<void()> look_at_devices = [&] {
    // Fingertips on the gripper are asked through its script: its answers wait for the world.
    const bool fingers_asked =
        on_script ? gripper.script_requests() > 0
                  : fingers[0]->stats().frames > 0 && fingers[1]->stats().frames > 0;
    const bool set_up = gripper.system_state().moving() && fingers_asked &&
                        std::chrono::steady_clock::now() - gripper_heard >= kDevicesQuiet;
    if (set_up) {
      std::cerr << "palpa-sim: the client set up the gripper and both fingertips: the world starts"
                << std::endl;
      controller->release();
      gripper.set_tap(nullptr);  // only the start-up's quiet was wanted
      return;
    }
    hold_timer.expires_after(std::chrono::milliseconds(1));
    hold_timer.async_wait([&](const error_code& ec) {
      if (!ec) {
        look_at_devices();
      }
    });
  };
  if (options.start_with_devices) {
    look_at_devices();
  }

  const std::array<std::uint16_t, 2> finger_ports{fingers[0]->tcp_port(), fingers[1]->tcp_port()};
  const std::array<std::string, 2> finger_ptys{fingers[0]->pty_path(), fingers[1]->pty_path()};
  const fs::path yaml_path = *dir / "palpad.yaml";
  const fs::path endpoints_path = *dir / "endpoints.json";
  std::string yaml;
  try {
    yaml = palpad_yaml(*setup, *dir, fri_endpoints, wsg_endpoint, finger_ports, finger_ptys,
                       *world_config, options);
  } catch (const YAML::Exception& e) {
    return error(yaml_error(options.config, e));
  }
  if (auto written = write_file(yaml_path, yaml); !written) {
    return error(written.error().message);
  }

  const nlohmann::json truth = truth_json(*world_config, options.seed);
  if (auto written = write_file(*dir / "truth.json", truth.dump(2) + "\n"); !written) {
    return error(written.error().message);
  }

  // The operator's hands, on this thread (the one that steps the world): truth.json follows the
  // object they leave in the cell ({"object": null, ...} when they took it away).
  palpa::sim::OperatorHands hands(world, *catalog);
  palpa::sim::ControlServer control(
      io,
      [&](std::string_view line) {
        driver.sync();
        const auto before = hands.changes();
        std::string answer = palpa::sim::answer_request(hands, line);
        if (hands.changes() != before) {
          const nlohmann::json present =
              world.has_object() ? truth_json(world.config(), options.seed)
                                 : nlohmann::json{{"object", nullptr}, {"seed", options.seed}};
          if (auto written = write_file(*dir / "truth.json", present.dump(2) + "\n"); !written) {
            std::cerr << "palpa-sim: " << written.error().message << "\n";
          }
        }
        return answer;
      },
      palpa::sim::kMaxRequestBytes, palpa::sim::answer_overlong_request());
  const fs::path control_path =
      options.control.empty() ? *dir / "operator.sock" : fs::absolute(options.control);
  if (auto listening = control.listen(control_path); !listening) {
    return error(listening.error().message);
  }

  nlohmann::json endpoints = {
      {"version", 1},
      {"pid", static_cast<long>(::getpid())},
      {"object", options.object},
      {"seed", options.seed},
      // Lockstep without --speed has no pace to name.
      {"speed", options.lockstep && !options.speed_given ? nlohmann::json(nullptr)
                                                         : nlohmann::json(options.speed)},
      {"lockstep", options.lockstep},
      {"palpad_config", yaml_path.string()},
      {"socket", (*dir / "palpad.sock").string()},
      {"control", control_path.string()},
      {"fri",
       {{"transport", "udp"},
        {"endpoint", palpa::sim::fri::to_string(fri_endpoints.mode)},
        {"host", fri_endpoints.controller.address().to_string()},
        {"port", fri_endpoints.controller.port()},
        {"client_host", fri_endpoints.client.address().to_string()},
        {"client_port", fri_endpoints.client.port()},
        {"client_bind", fri_endpoints.client_bind},
        {"namespace", fri_endpoints.netns ? fri_endpoints.netns->name() : std::string()},
        {"send_period_ms", setup->send_period_ms},
        {"framing", setup->version == pf::Version::k2_7 ? "2.7" : "1.x"}}},
      {"gripper", {{"transport", wsg_endpoint.transport}}},
      {"fingers", nlohmann::json::array()}};
  nlohmann::json& gripper_json = endpoints["gripper"];
  if (wsg_endpoint.transport == "serial") {
    gripper_json["pty"] = wsg_endpoint.pty;
    gripper_json["pty_device"] = wsg_endpoint.pty_device;
  } else {
    gripper_json["host"] = kClientAddress;
    gripper_json["port"] = wsg_endpoint.port;
    if (wsg_endpoint.transport == "udp") {
      gripper_json["local_port"] = wsg_endpoint.local_port;
    }
  }
  for (std::size_t i = 0; i < 2; ++i) {
    nlohmann::json f = {{"name", setup->fingers[i].name}, {"transport", options.finger_transport}};
    if (on_script) {
      f["script_finger"] = i;
    } else {
      // Both links are served whichever palpad.yaml names.
      f["host"] = kClientAddress;
      f["port"] = finger_ports[i];
      f["pty"] = fingers[i]->pty_path();
      f["pty_device"] = fingers[i]->pty_slave();
    }
    f["calibration"] = {{"model", setup->fingers[i].model},
                        {"file", setup->fingers[i].calibration.string()}};
    endpoints["fingers"].push_back(f);
  }
  if (auto written = write_file(endpoints_path, endpoints.dump(2) + "\n"); !written) {
    return error(written.error().message);
  }

  asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const error_code& ec, int) {
    if (ec) {
      return;
    }
    controller->stop();
    gripper.stop();
    control.stop();
    for (auto& f : fingers) {
      f->close();
    }
    io.stop();
  });

  std::cout << "palpa-sim ready: " << dir->string() << std::endl;
  io.run();
  // The controller's own lateness, apart from its client's (controller_emulator.hpp): what a
  // benchmark of palpad needs to tell a late palpad from a late simulator.
  {
    const auto& st = controller->stats();
    std::cerr << "palpa-sim: FRI controller sent " << st.sent << ", answers " << st.answers
              << ", missed " << st.missed << ", late " << st.late << "; its own lateness: overruns "
              << st.overruns << ", late sends " << st.late_sends << ", held-up ticks "
              << st.held_up_ticks << ", held-up sends " << st.held_up_sends << "\n";
  }

  // Gone: endpoints.json no longer names live endpoints (palpad.yaml, the store and the captures
  // stay).
  std::error_code ignored;
  fs::remove(endpoints_path, ignored);
  return 0;
}

}  // namespace

namespace {

int run_main(int argc, char** argv) {
  if (argc > 1 && std::string_view(argv[1]) == "operator") {
    return palpa::sim::operator_verb(argc - 1, argv + 1);
  }
  Options options;
  options.config = default_config();
  CLI::App app{
      "palpa-sim: the simulated cell (KUKA FRI controller, WSG 50, two fingertip sensors) around "
      "one "
      "physical world, on loopback. Writes DIR/endpoints.json and DIR/palpad.yaml once every "
      "endpoint "
      "listens, then prints \"palpa-sim ready: DIR\"; SIGTERM or SIGINT end it. "
      "`palpa-sim operator --help`: the operator's hands in a running palpa-sim.",
      "palpa-sim"};
  app.add_option("--catalog", options.catalog, "object catalog (config/catalog.yaml)")->required();
  app.add_option("--object", options.object, "name of the catalog object between the fingers")
      ->required();
  app.add_option("--seed", options.seed,
                 "seed of everything random in the world (same seed, same world)")
      ->capture_default_str();
  app.add_option("--speed", options.speed,
                 "world time per wall time (1 = real time; every emulator follows); with "
                 "--lockstep, the most world time per wall time")
      ->capture_default_str();
  app.add_flag("--lockstep", options.lockstep,
               "lockstep time: the world moves one FRI send period per monitoring message, the "
               "next sent as soon as the client answered (as fast as palpad answers, or at most "
               "--speed times real time when given)");
  app.add_flag("--start-with-devices", options.start_with_devices,
               "with --lockstep: the world starts once the FRI client has set the gripper homing "
               "and asked each fingertip for a frame (a whole cell's client, as palpad: runs that "
               "start at the same world time every time)");
  app.add_option("--runtime-dir", options.runtime_dir,
                 "folder for endpoints.json, palpad.yaml, the socket, store and captures "
                 "(default: a fresh folder under $XDG_RUNTIME_DIR or /tmp)");
  app.add_option("--config", options.config, "the palpad configuration the simulator starts from")
      ->capture_default_str();
  app.add_option(
         "--record-trace", options.record_trace,
         "serve nothing: run a scripted exploration of the world, write it to FILE as a "
         "palpa-trace (for `palpactl estimate FILE`) and its truth beside it (FILE's .jsonl "
         "replaced by .truth.json), and exit")
      ->type_name("FILE");
  app.add_option("--poses", options.poses,
                 "with --record-trace: the rotate poses, palpa (the start pose and tilts of 40 "
                 "deg about grasp x and the grasp line) or thesis (the source thesis's 0, 2.5, 5, "
                 "7.5, 10 deg about sensor x; physics.md 3.1)")
      ->capture_default_str();
  app.add_option("--fri-fault", options.fri_fault,
                 "test hook: once palpad's commands have moved the arm, one monitoring message "
                 "carries this fault for palpad's command guard to catch (" +
                     std::string(palpa::sim::fri::kFriFaultNames) + ")")
      ->type_name("KIND");
  app.add_option("--fri-endpoint", options.fri_endpoint,
                 "where the FRI controller sends from (docs/sim.md): loopback (127.0.0.2:P to "
                 "127.0.0.1:P), reply (127.0.0.1:Q to P on any address, for clients that answer "
                 "the sender), netns (P in a network namespace of its own, for clients that "
                 "bind INADDR_ANY:P and connect() to controller:P; root)")
      ->capture_default_str();
  app.add_option("--control", options.control,
                 "the operator's control socket (mode 0660; `palpa-sim operator`), default "
                 "DIR/operator.sock")
      ->type_name("PATH");
  app.add_option(
         "--gripper-transport", options.gripper_transport,
         "the gripper's link that palpad.yaml names (palpad's gripper.transport): tcp, udp, "
         "or serial (a pty, DIR/gripper.pty)")
      ->capture_default_str();
  app.add_option("--finger-transport", options.finger_transport,
                 "the fingertips' link that palpad.yaml names (palpad's fingers[i].transport): "
                 "tcp, serial (their ptys, DIR/<name>.pty), or wsg_script (plugged into the "
                 "gripper's finger ports, read through its script at ~50 Hz)")
      ->capture_default_str();
  app.add_option("--fri-port", options.fri_port,
                 "the FRI client's UDP port P (the KUKA SDK's default is 30200); default: a free "
                 "one, named in endpoints.json")
      ->type_name("P");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  options.speed_given = app.count("--speed") > 0;
  options.poses_given = app.count("--poses") > 0;
  // The emulators answer palpad on deadlines of milliseconds: no page of theirs may wait for the
  // disk (common/palpa/memory_lock.hpp). Where refused the simulator runs on, and says so.
  if (const std::string refused = palpa::lock_all_memory();
      !refused.empty() && !palpa::kAddressSanitizer) {
    std::cerr << "palpa-sim: memory not locked: " << refused << "\n";
  }
  try {
    return run(options);
  } catch (const std::exception& e) {
    std::cerr << "palpa-sim: " << e.what() << std::endl;
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  return palpa::run_program("palpa-sim", [&] { return run_main(argc, argv); });
}
