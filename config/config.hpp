// palpad's configuration: one YAML file read once at start (and again on SIGHUP) into typed structs
// with defaults, validated against the one schema of keys.cpp (the key table that both reads and
// writes the YAML). docs/configuration.md describes every key; the structs below carry the same
// names.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/fri/messages.hpp"
#include "palpa/phase.hpp"

namespace palpa::daemon {

// A configuration that cannot be used. what() is the whole message: the key path and the reason
// ("fri.send_period_ms: must be 1..100, got 0") or, for a YAML syntax error, its line and column
// ("line 3, column 7: YAML syntax error: ..."). Thrown only while loading.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class LogLevel { kTrace, kDebug, kInfo, kWarn, kError, kCritical, kOff };

struct ApiConfig {
  std::filesystem::path socket = "/run/palpa/palpad.sock";
  std::uint32_t mode = 0660;           // file mode of the socket when palpad binds it itself
  std::string group;                   // group that owns the socket; empty: the daemon's own group
  std::size_t max_line_bytes = 65536;  // longest request line a client may send
  std::size_t max_clients = 128;       // connections at once; more are refused
  std::size_t client_write_buffer_bytes = 1 << 20;  // unread output per client before it is dropped
  // Socket roles and bounds (issue 16, docs/interfaces.md "Roles").
  std::string operator_group;  // members may move the robot; root and palpad's user always may
  std::size_t max_answer_bytes = std::size_t{8} << 20;  // a longer answer is an error answer
  std::size_t max_batch = 64;                           // calls in one JSON-RPC batch
  std::uint32_t idle_timeout_s = 3600;  // a client silent this long is closed; 0: never

  bool operator==(const ApiConfig&) const = default;
};

struct LoggingConfig {
  LogLevel level = LogLevel::kInfo;

  bool operator==(const LoggingConfig&) const = default;
};

struct RealtimeConfig {
  int priority = 0;       // SCHED_FIFO priority 1..99; 0: off (normal scheduling)
  bool mlockall = false;  // lock all current and future pages in memory

  bool operator==(const RealtimeConfig&) const = default;
};

enum class FriFraming {
  kV1,
  kV2_7
};  // protocols.md §3.2: raw protobuf (1.x) or length + CRC-32 (2.7)

struct FriConfig {
  std::string local_address = "0.0.0.0";
  std::uint16_t port = 30200;
  std::string controller_address;  // empty: monitor only, never command (issue 16)
  // The port the controller sends from; unset: fri.port, as the real controller does (§3.1).
  // palpa-sim's --fri-endpoint reply sends from another one.
  std::optional<std::uint16_t> controller_port;
  int send_period_ms = 5;      // the robot application's FRI send period
  int receive_multiplier = 1;  // FRIConfiguration.setReceiveMultiplier(): answers every n-th
  FriFraming framing = FriFraming::kV1;
  fri::Quality min_quality =
      fri::Quality::kGood;      // below this the explorer does not command (§3.5)
  double late_margin_ms = 1.0;  // an answer later than this after its monitoring message is late
  int timeout_ms = 100;         // no monitoring message for this long: the stream is lost

  bool operator==(const FriConfig&) const = default;
};

enum class GripperTransport { kTcp, kUdp, kSerial, kCan };

struct CanConfig {
  std::string interface = "can0";
  std::uint32_t tx_id =
      0x001;  // protocols.md §1.10: the id NALT sends with; configuration, not a default
  std::optional<std::uint32_t> rx_id;  // empty: accept responses under any id (NALT does not check)

  bool operator==(const CanConfig&) const = default;
};

struct GripperConfig {
  GripperTransport transport = GripperTransport::kTcp;
  std::string host;                 // tcp, udp
  std::uint16_t port = 1000;        // tcp: the gripper's port; udp: the gripper's UDP port
  std::uint16_t local_port = 1501;  // udp: the port palpad binds (protocols.md §1.1)
  std::string device;               // serial
  std::uint32_t baud = 115200;      // serial
  CanConfig can;                    // can
  int timeout_ms = 1000;            // a request without its response for this long fails
  int auto_update_period_ms = 10;   // periodic 0x43/0x44/0x45 updates (§1.3); 0: poll
  double force_limit = 40.0;        // N, set (0x32) and read back (0x33) on every connect; the
                              // ceiling of every force limit palpad sends (protocols.md §1.7)
  // m, both or neither: set (0x34) and read back (0x35) on every connect; unset: left as they are.
  std::optional<double> soft_limit_minus;
  std::optional<double> soft_limit_plus;

  bool operator==(const GripperConfig&) const = default;
};

enum class FingerTransport { kSerial, kTcp, kWsgScript };
enum class CalibrationModel { kLinear, kNetwork };  // protocols.md §2.7

struct FingerConfig {
  std::string name;
  FingerTransport transport = FingerTransport::kSerial;
  std::string device;            // serial
  std::uint32_t baud = 1000000;  // serial (protocols.md §5: 1 Mbaud for USB-wired fingers)
  std::string host;              // tcp
  std::uint16_t port = 0;        // tcp
  int script_finger = 0;         // wsg_script: which of the gripper's finger ports (0 or 1)
  CalibrationModel calibration_model = CalibrationModel::kNetwork;
  std::filesystem::path calibration_file;
  int timeout_ms = 100;     // a frame request without its 50 bytes for this long fails
  int fault_time_ms = 500;  // no valid frame for this long: the finger is faulted

  bool operator==(const FingerConfig&) const = default;
};

struct LimitsConfig {
  double max_grip_force = 15.0;  // N, never exceeded in any phase (fragile objects)
  // rad/s per joint (A1…A7); the YAML gives one number for all or seven, each at most the iiwa 7's
  // rated speed (robot/kinematics.hpp).
  std::array<double, 7> joint_speed_limit{0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5};
  double joint_limit_margin_deg = 3.0;  // the guard's joint limits: this far inside the iiwa 7's
  double max_force = 30.0;              // N, magnitude of either fingertip's force
  double max_torque = 1.0;              // N·m, magnitude of either fingertip's moment

  bool operator==(const LimitsConfig&) const = default;
};

struct ToolConfig {
  std::array<double, 9> R_f_g{
      1, 0, 0, 0, 1, 0, 0, 0, 1};  // NOLINT(readability-identifier-naming): physics.md's name
  double d_offset = 0.0;           // m, d_f = width + d_offset (physics.md §1)

  bool operator==(const ToolConfig&) const = default;
};

// What the gripper does when a run aborts: hold its grip or open (docs/configuration.md, on_abort).
enum class AbortAction { kHold, kOpen };

// The rotate phase's poses (docs/configuration.md, rotate_poses): palpa's balanced cross, or the
// source thesis's 0–10° arc about grasp x, for explorations the thesis baseline is compared on
// (estimation/pose_set.hpp).
enum class RotatePoses { kPalpa, kThesis };

struct ExplorerConfig {
  // Named as the traces name them (common/palpa/phase.hpp).
  std::vector<Phase> phases{Phase::kContact, Phase::kRotate, Phase::kSqueeze, Phase::kSlide};
  double contact_threshold = 0.10;  // N, tared mean normal force (physics.md §3.3)
  // N, the grip of rotate's level hold and the least of its tilts (held constant across the poses)
  double rotate_grip_force = 8.0;
  // N, the most grip rotate may ask for to hold its tilts; empty: rotate_grip_force (the tilts
  // about the grasp line are then sized at that grip)
  std::optional<double> rotate_grip_max;
  // Share of the pads' torsional friction the rotate plan may use (physics.md §3.1 "Pivoting").
  double torsion_margin = 0.6;
  double com_hang_bound =
      0.025;  // m the COM may lie along gravity from the grasp line, unseen level
  double slide_grip_force = 3.0;    // N, the light grip of `slide`
  double squeeze_max_force = 12.0;  // N, where `squeeze` stops closing
  AbortAction on_abort = AbortAction::kHold;
  // m, where `palpactl open` opens the fingers to by default: room to place the widest object
  // (the catalog's 96 mm and the pads' 8 mm), inside the WSG 50's 110 mm stroke
  double open_width = 0.108;
  double com_std_bound = 0.002;   // m, a COM component with a larger spread is reported as null
  double approach_speed = 0.001;  // m/s, closing until contact
  int pad_steps = 10;             // closing steps of pad_calibration
  double pad_step = 1.25e-4;      // m
  int squeeze_steps = 10;         // closing steps of squeeze (fewer when squeeze_max_force is near)
  double squeeze_step = 3e-4;     // m
  double step_hold = 0.6;         // s averaged after each settled step
  double lift_height = 0.05;      // m the grasped object is lifted before rotating
  double rotate_tilt_deg = 40.0;  // tilt of the rotate poses about each axis of the cross
  RotatePoses rotate_poses = RotatePoses::kPalpa;
  double pose_hold = 1.0;                              // s averaged at each settled rotate pose
  std::array<double, 3> grasp_offset{0.0, 0.0, 0.15};  // m, grasp origin in the flange frame
  std::vector<double> slide_speeds{0.0025, 0.014};     // m/s, alternating directions
  double slide_time = 2.0;                             // s of motion per slide speed
  double slide_hold = 2.0;                             // s held after each slide stops
  int max_finger_age_ms = 100;         // a fingertip sample older than this aborts the run
  double torsion_coefficient = 0.004;  // m: torsional friction per finger = this · grip force
  std::optional<double> pad_k;  // N/mⁿ: a calibrated pad model for the trace header; empty: none
  double pad_n = 2.0;           // its exponent
  // `explore` waits this long (steady clock) for devices coming up (cell_readiness.hpp)
  int cell_wait_ms = 30000;
  // Pad calibration (issue 17): the relative std of the configured pad_k, carried into the
  // stiffness spread of a run that no stored pad calibration covers (docs/configuration.md).
  double pad_k_rel_std = 0.2;

  bool operator==(const ExplorerConfig&) const = default;
};

struct StoreConfig {
  std::filesystem::path database = "/var/lib/palpa/palpa.db";
  std::filesystem::path capture_dir = "/var/lib/palpa/captures";
  bool capture = true;
  std::uint64_t capture_max_bytes = std::uint64_t{1} << 30;  // one run's capture file

  bool operator==(const StoreConfig&) const = default;
};

struct RecognitionConfig {
  // The model file of `palpactl model train` (docs/recognition.md). Set: palpad recognises the
  // object after every finished exploration and answers `recognize`; empty: it does neither.
  std::optional<std::filesystem::path> model;

  bool operator==(const RecognitionConfig&) const = default;
};

struct Config {
  std::filesystem::path
      source;  // the file it was read from (absolute); empty when parsed from text
  ApiConfig api;
  LoggingConfig logging;
  RealtimeConfig realtime;
  FriConfig fri;
  GripperConfig gripper;
  std::array<FingerConfig, 2> fingers;
  LimitsConfig limits;
  ToolConfig tool;
  ExplorerConfig explorer;
  StoreConfig store;
  RecognitionConfig recognition;

  bool operator==(const Config&) const = default;
};

// What loading checks of the recognition model file: palpad needs it (an existing, regular,
// readable file; whether it loads is for the loader of the model, see
// daemon/recognition_model.hpp), `palpactl model train` reads the configuration for its store and
// may be about to write that file.
enum class ModelFile { kMustExist, kMayBeMissing };

// Reads and validates a file; relative paths in it resolve against its folder. Throws ConfigError.
Config load_config(const std::filesystem::path& file, ModelFile model = ModelFile::kMustExist);

// The same from text; relative paths resolve against base_dir.
Config parse_config(std::string_view yaml, const std::filesystem::path& base_dir,
                    ModelFile model = ModelFile::kMustExist);

// The effective configuration as YAML, every key with its value (defaults included); parsing it
// gives the same Config back.
std::string to_yaml(const Config& config);

std::string_view to_string(LogLevel v);
std::string_view to_string(FriFraming v);
std::string_view to_string(GripperTransport v);
std::string_view to_string(FingerTransport v);
std::string_view to_string(CalibrationModel v);
std::string_view to_string(AbortAction v);

}  // namespace palpa::daemon
