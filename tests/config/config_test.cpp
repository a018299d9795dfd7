// The configuration schema: defaults, the shipped files, relative paths, and broken files each with
// its exact message.
#include <gtest/gtest.h>

#include <string>

#include "config/config.hpp"

namespace palpa::daemon {
namespace {

namespace fs = std::filesystem;

const std::string kMinimal =
    "fri:\n"
    "  send_period_ms: 5\n"
    "gripper:\n"
    "  host: 192.168.1.20\n"
    "fingers:\n"
    "  - transport: serial\n"
    "    device: /dev/ttyUSB0\n"
    "    calibration: {file: f1.net}\n"
    "  - transport: serial\n"
    "    device: /dev/ttyUSB1\n"
    "    calibration: {model: linear, file: /etc/palpa/f2.txt}\n";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) {
    text.replace(at, from.size(), to);
  }
  return text;
}

std::string error_of(const std::string& yaml) {
  try {
    (void)parse_config(yaml, "/base");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(DaemonConfig, MinimalFileGetsTheDefaults) {
  const Config c = parse_config(kMinimal, "/base/dir");
  EXPECT_EQ(c.api.socket, "/run/palpa/palpad.sock");
  EXPECT_EQ(c.api.mode, 0660u);
  EXPECT_EQ(c.api.max_line_bytes, 65536u);
  EXPECT_EQ(c.logging.level, LogLevel::kInfo);
  EXPECT_EQ(c.realtime.priority, 0);
  EXPECT_EQ(c.fri.port, 30200);
  EXPECT_EQ(c.fri.send_period_ms, 5);
  EXPECT_EQ(c.fri.framing, FriFraming::kV1);
  EXPECT_EQ(c.gripper.transport, GripperTransport::kTcp);
  EXPECT_EQ(c.gripper.host, "192.168.1.20");
  EXPECT_EQ(c.gripper.port, 1000);
  EXPECT_EQ(c.fingers[0].name, "finger1");
  EXPECT_EQ(c.fingers[1].name, "finger2");
  EXPECT_EQ(c.fingers[0].baud, 1000000u);
  EXPECT_EQ(c.fingers[0].calibration_model, CalibrationModel::kNetwork);
  EXPECT_EQ(c.fingers[1].calibration_model, CalibrationModel::kLinear);
  EXPECT_EQ(c.explorer.phases,
            (std::vector<palpa::Phase>{palpa::Phase::kContact, palpa::Phase::kRotate,
                                       palpa::Phase::kSqueeze, palpa::Phase::kSlide}));
  EXPECT_EQ(c.explorer.on_abort, AbortAction::kHold);
  EXPECT_EQ(c.explorer.rotate_poses, RotatePoses::kPalpa);
  EXPECT_TRUE(c.store.capture);
}

TEST(DaemonConfig, RelativePathsResolveAgainstTheFilesFolder) {
  const Config c = parse_config(kMinimal +
                                    "store:\n  database: ../db/palpa.db\n  capture_dir: captures\n"
                                    "api:\n  socket: run/palpad.sock\n",
                                "/base/dir");
  EXPECT_EQ(c.fingers[0].calibration_file, fs::path("/base/dir/f1.net"));
  EXPECT_EQ(c.fingers[1].calibration_file, fs::path("/etc/palpa/f2.txt"));
  EXPECT_EQ(c.store.database, fs::path("/base/db/palpa.db"));
  EXPECT_EQ(c.store.capture_dir, fs::path("/base/dir/captures"));
  EXPECT_EQ(c.api.socket, fs::path("/base/dir/run/palpad.sock"));
}

TEST(DaemonConfig, AFullFileIsReadAsWritten) {
  const std::string yaml = kMinimal +
                           "api:\n  mode: \"0600\"\n  group: palpa\n  max_clients: 7\n"
                           "logging:\n  level: debug\n"
                           "realtime:\n  priority: 80\n  mlockall: true\n"
                           "limits:\n  max_grip_force: 20\n"
                           "tool:\n  R_f_g: [0, -1, 0, 1, 0, 0, 0, 0, 1]\n  d_offset: 0.012\n"
                           "explorer:\n  phases: [pad_calibration, contact]\n  on_abort: open\n"
                           "  rotate_grip_force: 18\n  rotate_poses: thesis\n";
  const Config c = parse_config(
      replaced(yaml, "send_period_ms: 5", "send_period_ms: 2\n  framing: \"2.7\""), "/b");
  EXPECT_EQ(c.api.mode, 0600u);
  EXPECT_EQ(c.api.group, "palpa");
  EXPECT_EQ(c.api.max_clients, 7u);
  EXPECT_EQ(c.logging.level, LogLevel::kDebug);
  EXPECT_EQ(c.realtime.priority, 80);
  EXPECT_TRUE(c.realtime.mlockall);
  EXPECT_EQ(c.fri.send_period_ms, 2);
  EXPECT_EQ(c.fri.framing, FriFraming::kV2_7);
  EXPECT_EQ(c.tool.R_f_g[1], -1.0);
  EXPECT_EQ(c.tool.d_offset, 0.012);
  EXPECT_EQ(c.explorer.phases,
            (std::vector<palpa::Phase>{palpa::Phase::kPadCalibration, palpa::Phase::kContact}));
  EXPECT_EQ(c.explorer.on_abort, AbortAction::kOpen);
  EXPECT_EQ(c.explorer.rotate_grip_force, 18.0);
  EXPECT_EQ(c.explorer.rotate_poses, RotatePoses::kThesis);
  EXPECT_EQ(parse_config(to_yaml(c), "/b").explorer.rotate_poses, RotatePoses::kThesis);
}

TEST(DaemonConfig, GripperLimitsAreReadAndWrittenBack) {
  const Config d = parse_config(kMinimal, "/etc/palpa");
  EXPECT_EQ(d.gripper.force_limit, 40.0);
  EXPECT_FALSE(d.gripper.soft_limit_minus.has_value());
  EXPECT_FALSE(d.gripper.soft_limit_plus.has_value());
  EXPECT_EQ(to_yaml(d).find("soft_limit"), std::string::npos) << to_yaml(d);
  const Config c =
      parse_config(replaced(kMinimal, "host: 192.168.1.20\n",
                            "host: 192.168.1.20\n  force_limit: 20\n  soft_limit_minus: 0.002\n"
                            "  soft_limit_plus: 0.105\n"),
                   "/etc/palpa");
  EXPECT_EQ(c.gripper.force_limit, 20.0);
  EXPECT_EQ(c.gripper.soft_limit_minus, 0.002);
  EXPECT_EQ(c.gripper.soft_limit_plus, 0.105);
  EXPECT_EQ(parse_config(to_yaml(c), "/etc/palpa"), c) << to_yaml(c);
}

TEST(DaemonConfig, ExplorerMotionKeysAreReadAndDefaulted) {
  const Config d = parse_config(kMinimal, "/etc/palpa");
  EXPECT_EQ(d.explorer.slide_speeds, (std::vector<double>{0.0025, 0.014}));
  EXPECT_EQ(d.explorer.grasp_offset, (std::array<double, 3>{0.0, 0.0, 0.15}));
  EXPECT_FALSE(d.explorer.pad_k);
  EXPECT_EQ(d.explorer.squeeze_steps, 10);
  EXPECT_EQ(d.explorer.max_finger_age_ms, 100);
  const Config c =
      parse_config(kMinimal +
                       "explorer:\n  slide_speeds: [0.001, 0.01, 0.02]\n"
                       "  grasp_offset: [0, 0.01, 0.2]\n  pad_k: 4.8e6\n  pad_n: 1.5\n"
                       "  squeeze_steps: 6\n  squeeze_step: 0.0005\n  lift_height: 0.06\n"
                       "  rotate_tilt_deg: 30\n  max_finger_age_ms: 50\n"
                       "  torsion_coefficient: 0.003\n  slide_time: 1.5\n",
                   "/etc/palpa");
  EXPECT_EQ(c.explorer.slide_speeds, (std::vector<double>{0.001, 0.01, 0.02}));
  EXPECT_EQ(c.explorer.grasp_offset, (std::array<double, 3>{0.0, 0.01, 0.2}));
  ASSERT_TRUE(c.explorer.pad_k);
  EXPECT_EQ(*c.explorer.pad_k, 4.8e6);
  EXPECT_EQ(c.explorer.pad_n, 1.5);
  EXPECT_EQ(c.explorer.squeeze_steps, 6);
  EXPECT_EQ(c.explorer.squeeze_step, 0.0005);
  EXPECT_EQ(c.explorer.lift_height, 0.06);
  EXPECT_EQ(c.explorer.rotate_tilt_deg, 30.0);
  EXPECT_EQ(c.explorer.max_finger_age_ms, 50);
  EXPECT_EQ(c.explorer.torsion_coefficient, 0.003);
  EXPECT_EQ(c.explorer.slide_time, 1.5);
  // The effective configuration writes them out and reads back the same.
  EXPECT_EQ(parse_config(to_yaml(c), "/etc/palpa"), c);
}

// Issue 16: the guard's keys — one speed or seven, the joint-limit margin, the receive multiplier.
TEST(DaemonConfig, GuardKeysAreReadAndWrittenBack) {
  const Config d = parse_config(kMinimal, "/etc/palpa");
  EXPECT_EQ(d.fri.receive_multiplier, 1);
  EXPECT_EQ(d.limits.joint_limit_margin_deg, 3.0);
  for (double v : d.limits.joint_speed_limit) {
    EXPECT_EQ(v, 0.5);
  }
  const Config one = parse_config(kMinimal + "limits:\n  joint_speed_limit: 0.3\n", "/etc/palpa");
  for (double v : one.limits.joint_speed_limit) {
    EXPECT_EQ(v, 0.3);
  }
  EXPECT_EQ(parse_config(to_yaml(one), "/etc/palpa"), one);
  const Config c = parse_config(
      replaced(kMinimal, "send_period_ms: 5", "send_period_ms: 5\n  receive_multiplier: 2") +
          "limits:\n  joint_speed_limit: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]\n"
          "  joint_limit_margin_deg: 10\n",
      "/etc/palpa");
  EXPECT_EQ(c.fri.receive_multiplier, 2);
  EXPECT_EQ(c.limits.joint_limit_margin_deg, 10.0);
  EXPECT_EQ(c.limits.joint_speed_limit[0], 0.1);
  EXPECT_EQ(c.limits.joint_speed_limit[6], 0.7);
  EXPECT_EQ(parse_config(to_yaml(c), "/etc/palpa"), c) << to_yaml(c);
}

// fri.controller_port: unset on a cell (the controller sends from fri.port, §3.1); palpa-sim's
// --fri-endpoint reply writes it.
TEST(DaemonConfig, ControllerPortIsOptionalAndWrittenBack) {
  const Config d = parse_config(kMinimal, "/etc/palpa");
  EXPECT_FALSE(d.fri.controller_port);
  EXPECT_EQ(parse_config(to_yaml(d), "/etc/palpa"), d) << to_yaml(d);
  const Config c = parse_config(
      replaced(kMinimal, "send_period_ms: 5", "send_period_ms: 5\n  controller_port: 30201"),
      "/etc/palpa");
  ASSERT_TRUE(c.fri.controller_port);
  EXPECT_EQ(*c.fri.controller_port, 30201);
  EXPECT_EQ(parse_config(to_yaml(c), "/etc/palpa"), c) << to_yaml(c);
}

TEST(DaemonConfig, ShippedFilesAreValid) {
  for (const char* name : {"palpad.yaml", "sim.yaml"}) {
    SCOPED_TRACE(name);
    const fs::path file = fs::path(PALPA_SOURCE_DIR) / "config" / name;
    Config c;
    ASSERT_NO_THROW(c = load_config(file));
    EXPECT_EQ(c.source, file.lexically_normal());
    // Relative paths resolve against the file's folder (sim.yaml's are in config/fingers/sim1, …).
    const std::string fingers =
        (fs::path(PALPA_SOURCE_DIR) / "config/fingers/").lexically_normal().string();
    EXPECT_EQ(c.fingers[0].calibration_file.string().rfind(fingers, 0), 0U)
        << c.fingers[0].calibration_file;
  }
  const Config real = load_config(fs::path(PALPA_SOURCE_DIR) / "config/palpad.yaml");
  EXPECT_EQ(real.gripper.host, "192.168.1.20");
  EXPECT_EQ(real.gripper.port, 1000);
  EXPECT_EQ(real.fri.port, 30200);
  const Config sim = load_config(fs::path(PALPA_SOURCE_DIR) / "config/sim.yaml");
  EXPECT_EQ(sim.gripper.host, "127.0.0.1");
  EXPECT_EQ(sim.fri.local_address, "127.0.0.1");
}

TEST(DaemonConfig, EffectiveConfigurationReadsBackTheSame) {
  for (const char* name : {"palpad.yaml", "sim.yaml"}) {
    const Config c = load_config(fs::path(PALPA_SOURCE_DIR) / "config" / name);
    Config back = parse_config(to_yaml(c), "/elsewhere");
    back.source = c.source;
    EXPECT_EQ(back, c) << to_yaml(c);
  }
  const Config minimal = parse_config(kMinimal, "/base");
  EXPECT_EQ(parse_config(to_yaml(minimal), "/x"), minimal);
}

TEST(DaemonConfig, MissingFileNamesIt) {
  try {
    (void)load_config("/nonexistent/palpad.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "/nonexistent/palpad.yaml: cannot read: No such file or directory");
  }
}

struct Broken {
  std::string yaml;
  std::string message;
};

void PrintTo(const Broken& b, std::ostream* os) {
  *os << b.message;
}

// Found by tests/fuzz/config: a string that is not UTF-8 (here a lone continuation byte in a host)
// loaded, and to_yaml wrote it back as text that loaded to another host. YAML is UTF-8: refused.
TEST(DaemonConfig, TextThatIsNotUtf8IsRefusedNamingTheKey) {
  EXPECT_EQ(error_of(replaced(kMinimal, "host: 192.168.1.20",
                              "host: 192.168.\x88"
                              "1.20")),
            "gripper.host: must be UTF-8 text, got bytes that are not");
  EXPECT_EQ(error_of(replaced(kMinimal, "host: 192.168.1.20",
                              "host: 192.168.\xC0\xAE"
                              "1.20")),
            "gripper.host: must be UTF-8 text, got bytes that are not");  // overlong '.'
  // UTF-8 text passes, and survives the round trip.
  const Config c =
      parse_config(replaced(kMinimal, "host: 192.168.1.20", "host: k\xC3\xBChlschrank"), "/base");
  EXPECT_EQ(c.gripper.host, "k\xC3\xBChlschrank");
  EXPECT_EQ(parse_config(to_yaml(c), "/base").gripper.host, c.gripper.host);
}

class DaemonConfigBroken : public ::testing::TestWithParam<Broken> {};

TEST_P(DaemonConfigBroken, GivesItsExactMessage) {
  EXPECT_EQ(error_of(GetParam().yaml), GetParam().message);
}

const std::string kDigits(120, 'a');

INSTANTIATE_TEST_SUITE_P(
    Files, DaemonConfigBroken,
    ::testing::Values(
        Broken{replaced(kMinimal, "send_period_ms: 5", "send_period_ms: 0"),
               "fri.send_period_ms: must be 1..100, got 0"},
        Broken{replaced(kMinimal, "  send_period_ms: 5\n", "  port: 30200\n"),
               "fri.send_period_ms: required key missing"},
        Broken{kMinimal + "api:\n  sockett: /tmp/x.sock\n", "api.sockett: unknown key"},
        Broken{kMinimal + "logginng:\n  level: info\n", "logginng: unknown key"},
        Broken{replaced(kMinimal, "send_period_ms: 5", "send_period_ms: 5\n  framing: 3.0"),
               "fri.framing: must be one of \"1.x\", \"2.7\", got \"3.0\""},
        Broken{replaced(kMinimal, "send_period_ms: 5", "send_period_ms: 5\n  port: http"),
               "fri.port: must be an integer, got \"http\""},
        Broken{replaced(kMinimal, "send_period_ms: 5", "send_period_ms: 5\n  controller_port: 0"),
               "fri.controller_port: must be 1..65535, got 0"},
        Broken{replaced(kMinimal, "send_period_ms: 5", "send_period_ms: 5\n  late_margin_ms: 5"),
               "fri.late_margin_ms: must be less than fri.send_period_ms (5), got 5"},
        Broken{replaced(kMinimal, "send_period_ms: 5", "send_period_ms: 5\n  local_address: robot"),
               "fri.local_address: must be an IP address, got \"robot\""},
        Broken{replaced(kMinimal, "send_period_ms: 5", "send_period_ms: 5\n  send_period_ms: 6"),
               "fri.send_period_ms: duplicate key (line 3)"},
        Broken{replaced(kMinimal, "  host: 192.168.1.20\n", "  transport: bluetooth\n"),
               "gripper.transport: must be one of \"tcp\", \"udp\", \"serial\", \"can\", got "
               "\"bluetooth\""},
        Broken{replaced(kMinimal, "  host: 192.168.1.20\n", "  port: 1000\n"),
               "gripper.host: required for transport tcp"},
        Broken{replaced(kMinimal, "  host: 192.168.1.20\n",
                        "  transport: can\n  can: {tx_id: 0x800}\n"),
               "gripper.can.tx_id: must be 0..2047, got 2048"},
        Broken{
            replaced(kMinimal, "host: 192.168.1.20\n", "host: 192.168.1.20\n  force_limit: 90\n"),
            "gripper.force_limit: must be 5..80, got 90"},
        Broken{replaced(kMinimal, "host: 192.168.1.20\n",
                        "host: 192.168.1.20\n  soft_limit_minus: 0.01\n"),
               "gripper.soft_limit_plus: required with gripper.soft_limit_minus"},
        Broken{replaced(kMinimal, "host: 192.168.1.20\n",
                        "host: 192.168.1.20\n  soft_limit_plus: 0.1\n"),
               "gripper.soft_limit_minus: required with gripper.soft_limit_plus"},
        Broken{replaced(kMinimal, "host: 192.168.1.20\n",
                        "host: 192.168.1.20\n  soft_limit_minus: 0.05\n  soft_limit_plus: 0.05\n"),
               "gripper.soft_limit_plus: must be greater than gripper.soft_limit_minus (0.05), "
               "got 0.05"},
        Broken{replaced(kMinimal, "host: 192.168.1.20\n",
                        "host: 192.168.1.20\n  soft_limit_minus: 0\n  soft_limit_plus: 0.2\n"),
               "gripper.soft_limit_plus: must be 0..0.11, got 0.2"},
        Broken{kMinimal.substr(0, kMinimal.find("  - transport: serial\n    device: /dev/ttyUSB1")),
               "fingers: must list exactly 2 fingers, got 1"},
        Broken{
            replaced(kMinimal, "device: /dev/ttyUSB1\n", "device: /dev/ttyUSB1\n    baud: 12345\n"),
            "fingers[1].baud: must be one of 9600, 19200, 38400, 57600, 115200, 230400, 460800, "
            "500000, 921600, "
            "1000000, 1500000, 2000000, 3000000, 4000000, got 12345"},
        Broken{
            replaced(kMinimal, "{file: f1.net}", "{model: spline, file: f1.net}"),
            "fingers[0].calibration.model: must be one of \"linear\", \"network\", got \"spline\""},
        Broken{replaced(kMinimal, "{file: f1.net}", "{model: linear}"),
               "fingers[0].calibration.file: required key missing"},
        Broken{replaced(kMinimal, "device: /dev/ttyUSB1\n",
                        "device: /dev/ttyUSB1\n    name: finger1\n"),
               "fingers[1].name: must differ from fingers[0].name, got \"finger1\""},
        Broken{replaced(kMinimal, "device: /dev/ttyUSB0\n",
                        "device: /dev/ttyUSB0\n    timeout_ms: 100\n    fault_time_ms: 50\n"),
               "fingers[0].fault_time_ms: must be at least fingers[0].timeout_ms (100), got 50"},
        Broken{kMinimal + "limits:\n  joint_speed_limit: [0.5, 0.5]\n",
               "limits.joint_speed_limit: must be a number or a list of 7 numbers (rad/s), got a "
               "list of 2"},
        Broken{kMinimal + "limits:\n  joint_speed_limit: [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 3.2]\n",
               "limits.joint_speed_limit[6]: must be 0.01..3.142 rad/s (A7's rated 180 deg/s), "
               "got 3.2"},
        Broken{
            kMinimal + "limits:\n  joint_speed_limit: 1.8\n",
            "limits.joint_speed_limit: must be 0.01..1.710 rad/s (A1's rated 98 deg/s), got 1.8"},
        Broken{kMinimal + "limits:\n  joint_limit_margin_deg: 45\n",
               "limits.joint_limit_margin_deg: must be 0..30, got 45"},
        Broken{
            replaced(kMinimal, "send_period_ms: 5", "send_period_ms: 5\n  receive_multiplier: 0"),
            "fri.receive_multiplier: must be 1..100, got 0"},
        Broken{kMinimal + "realtime:\n  priority: 120\n",
               "realtime.priority: must be 1..99 or off, got 120"},
        Broken{kMinimal + "realtime:\n  mlockall: maybe\n",
               "realtime.mlockall: must be true or false, got \"maybe\""},
        Broken{kMinimal + "api:\n  mode: \"0999\"\n",
               "api.mode: must be an octal file mode 0..0777, got \"0999\""},
        Broken{kMinimal + "api:\n  socket: /" + kDigits + "\n",
               "api.socket: must be at most 107 bytes long, got 121"},
        Broken{kMinimal + "api:\n  max_line_bytes: 10\n",
               "api.max_line_bytes: must be 256..16777216, got 10"},
        Broken{kMinimal + "logging:\n  level: verbose\n",
               "logging.level: must be one of \"trace\", \"debug\", \"info\", \"warn\", \"error\", "
               "\"critical\", "
               "\"off\", got \"verbose\""},
        Broken{kMinimal + "explorer:\n  rotate_grip_force: 20\n",
               "explorer.rotate_grip_force: must not exceed limits.max_grip_force (15), got 20"},
        Broken{kMinimal + "explorer:\n  contact_threshold: 4\n",
               "explorer.slide_grip_force: must exceed explorer.contact_threshold (4), got 3"},
        Broken{kMinimal + "explorer:\n  phases: [contact, squish]\n",
               "explorer.phases[1]: must be one of \"pad_calibration\", \"contact\", \"rotate\", "
               "\"squeeze\", "
               "\"slide\", got \"squish\""},
        Broken{kMinimal + "explorer:\n  rotate_poses: cross\n",
               "explorer.rotate_poses: must be one of \"palpa\", \"thesis\", got \"cross\""},
        Broken{kMinimal + "explorer:\n  phases: [rotate, rotate]\n",
               "explorer.phases[1]: \"rotate\" is listed twice"},
        Broken{kMinimal + "explorer:\n  com_std_bound: -1\n",
               "explorer.com_std_bound: must be 1e-05..0.1, got -1"},
        Broken{kMinimal + "explorer:\n  slide_speeds: []\n",
               "explorer.slide_speeds: must be a list of 1..4 speeds, got a list"},
        Broken{kMinimal + "explorer:\n  slide_speeds: [0.002, 0.5]\n",
               "explorer.slide_speeds[1]: must be 0.0001..0.05 m/s, got \"0.5\""},
        Broken{kMinimal + "explorer:\n  grasp_offset: [0, 0]\n",
               "explorer.grasp_offset: must be a list of 3 numbers, got a list"},
        Broken{kMinimal + "explorer:\n  grasp_offset: [0, 0, 2]\n",
               "explorer.grasp_offset[2]: must be -0.5..0.5, got \"2\""},
        Broken{kMinimal + "explorer:\n  pad_n: 4\n", "explorer.pad_n: must be 1..3, got 4"},
        Broken{kMinimal + "explorer:\n  squeeze_steps: 0\n",
               "explorer.squeeze_steps: must be 1..50, got 0"},
        Broken{kMinimal + "explorer:\n  max_finger_age_ms: 5000\n",
               "explorer.max_finger_age_ms: must be 1..1000, got 5000"},
        Broken{kMinimal + "tool:\n  R_f_g: [1, 0, 0, 0, 1, 0, 0, 0]\n",
               "tool.R_f_g: must be a list of 9 numbers (row-major), got 8"},
        Broken{kMinimal + "tool:\n  R_f_g: [1, 0, 0, 0, 1, 0, 0, 0, -1]\n",
               "tool.R_f_g: must be a rotation matrix: determinant is -1"},
        Broken{kMinimal + "tool:\n  R_f_g: [1, 0, 0, 0, 2, 0, 0, 0, 1]\n",
               "tool.R_f_g: must be a rotation matrix: R·Rᵀ differs from I by 3"},
        Broken{kMinimal + "limits:\n  max_force: .nan\n",
               "limits.max_force: must be a number, got \".nan\""},
        Broken{kMinimal + "store: [database]\n", "store: must be a map, got a list"},
        Broken{kMinimal + "version: 2\n", "version: must be 1..1, got 2"},
        Broken{"fri:\n  send_period_ms: [1, 2\ngripper: {}\n",
               "line 3, column 8: YAML syntax error: end of sequence flow not found"},
        Broken{"fri:\n  send_period_ms: 5\n   port: 1\n",
               "line 3, column 8: YAML syntax error: illegal map value"},
        Broken{"fri:\n  send_period_ms: 5\n", "gripper: required key missing"},
        Broken{"gripper: {host: h}\n", "fri: required key missing"},
        Broken{"", "configuration: is empty"}));

}  // namespace
}  // namespace palpa::daemon
