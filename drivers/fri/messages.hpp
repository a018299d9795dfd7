// The FRI messages as palpa uses them (protocols.md §3.5, §3.6): plain fixed-size structs,
// independent of the nanopb-generated ones, so that the session, the emulator and the tests never
// see nanopb.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace palpa::fri {

inline constexpr std::size_t kJointCount = 7;  // NUMBER_OF_JOINTS, §3.4
using JointArray = std::array<double, kJointCount>;
using CartesianArray = std::array<double, 6>;  // [Fx, Fy, Fz, τA, τB, τC]

inline constexpr std::uint32_t kMonitoringMessageId = 0x245142;  // LBRMONITORMESSAGEID, §3.4
inline constexpr std::uint32_t kCommandMessageId = 0x34001;      // LBRCOMMANDMESSAGEID, §3.4
inline constexpr std::size_t kMaxDatagramSize = 1500;            // both directions, §3.1

// Wire variants (§3.2): the 1.x schema as raw protobuf (palpa's default, §5); the 2.x schema as raw
// protobuf (2.5) or framed as [uint32 LE length][protobuf][uint32 LE CRC-32] (2.7).
enum class Version : std::uint8_t { k1, k2_5, k2_7 };
inline constexpr bool uses_schema_2(Version v) {
  return v != Version::k1;
}
inline constexpr bool uses_framing(Version v) {
  return v == Version::k2_7;
}

// How an encoder writes repeated doubles of JointValues: the SDK writes them unpacked (§3.3); what
// the controller writes is UNCERTAIN (§4), and every decoder accepts both.
enum class JointArrayEncoding : std::uint8_t { kUnpacked, kPacked };

enum class SessionState : std::uint8_t {
  kIdle = 0,
  kMonitoringWait = 1,
  kMonitoringReady = 2,
  kCommandingWait = 3,
  kCommandingActive = 4,
};
enum class Quality : std::uint8_t { kPoor = 0, kFair = 1, kGood = 2, kExcellent = 3 };
enum class SafetyState : std::uint8_t {
  kNormal = 0,
  kStopLevel0 = 1,
  kStopLevel1 = 2,
  kStopLevel2 = 3
};
enum class OperationMode : std::uint8_t { kT1 = 0, kT2 = 1, kAutomatic = 2 };
enum class DriveState : std::uint8_t { kOff = 0, kTransitioning = 1, kActive = 2 };
enum class ControlMode : std::uint8_t {
  kPosition = 0,
  kCartesianImpedance = 1,
  kJointImpedance = 2,
  kNone = 3,
};
enum class ClientCommandMode : std::uint8_t {
  kNoCommand = 0,
  kPosition = 1,  // JOINT_POSITION in 2.x
  kWrench = 2,
  kTorque = 3,
  kCartesianPose = 4,  // 2.x only
};
enum class OverlayType : std::uint8_t { kNone = 0, kJoint = 1, kCartesian = 2 };

const char* to_string(SessionState s) noexcept;
const char* to_string(Quality q) noexcept;

struct Header {
  std::uint32_t message_id = 0;
  std::uint32_t sequence = 0;
  std::uint32_t reflected_sequence = 0;
};

struct TimeStamp {
  std::uint32_t sec = 0;
  std::uint32_t nanosec = 0;
};

struct ConnectionInfo {
  SessionState session_state = SessionState::kIdle;
  Quality quality = Quality::kPoor;
  std::optional<std::uint32_t> send_period_ms;
  std::optional<std::uint32_t> receive_multiplier;
};

struct RobotInfo {
  std::optional<std::int32_t> joint_count;
  std::optional<SafetyState> safety_state;
  std::optional<std::array<DriveState, kJointCount>> drive_state;  // one per joint, or none
  std::optional<OperationMode> operation_mode;
  std::optional<ControlMode> control_mode;
};

// 2.x: [t_x, t_y, t_z (mm), q_w, q_x, q_y, q_z].
using QuaternionPose = std::array<double, 7>;

struct Redundancy {
  std::uint8_t strategy = 0;  // 0 E1, 4 NONE
  double value = 0.0;         // E1: joint A3 position, rad
};

// FRIMonitoringMessage (controller → client). Only what palpa reads or the emulator writes; the
// decoder checks IO values and transformations but reports only how many there were.
struct MonitoringMessage {
  Header header;
  std::optional<RobotInfo> robot_info;
  // monitorData
  std::optional<JointArray> measured_joint_position;      // rad
  std::optional<JointArray> measured_torque;              // N·m
  std::optional<JointArray> commanded_joint_position;     // rad, 1.x only
  std::optional<JointArray> commanded_torque;             // N·m
  std::optional<JointArray> external_torque;              // N·m
  std::optional<CartesianArray> external_force;           // 2.7 only
  std::optional<QuaternionPose> measured_cartesian_pose;  // 2.x only
  std::optional<Redundancy> measured_redundancy;          // 2.x only
  std::optional<TimeStamp> timestamp;
  std::uint8_t read_io_count = 0;
  std::optional<ConnectionInfo> connection_info;
  // ipoData
  std::optional<JointArray> ipo_joint_position;  // rad, present while a joint overlay runs
  std::optional<ClientCommandMode> client_command_mode;
  std::optional<OverlayType> overlay_type;
  std::optional<double> tracking_performance;
  std::uint8_t requested_transformation_count = 0;
};

// FRICommandMessage (client → controller): header, and the command data palpa sends.
struct CommandMessage {
  Header header;
  std::optional<JointArray> joint_position;  // rad
  std::optional<CartesianArray> wrench;      // cartesianWrenchFeedForward
  std::optional<JointArray> joint_torque;    // N·m
};

}  // namespace palpa::fri
