// Typed requests and responses for every command of protocols.md §1.7 and the script commands of
// §1.8. Values are in the gripper's own units (mm, mm/s, mm/s², N, ms), and the names say so; the
// session converts to SI. Pure: no I/O.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "drivers/wsg50/frame.hpp"
#include "drivers/wsg50/status.hpp"
#include "palpa/result.hpp"

namespace palpa::wsg50 {

enum class CommandId : std::uint8_t {
  kLoop = 0x06,
  kDisconnect = 0x07,
  kHoming = 0x20,
  kMove = 0x21,
  kStop = 0x22,
  kFastStop = 0x23,
  kAckFastStop = 0x24,
  kGrasp = 0x25,
  kRelease = 0x26,
  kSetAcceleration = 0x30,
  kGetAcceleration = 0x31,
  kSetForceLimit = 0x32,
  kGetForceLimit = 0x33,
  kSetSoftLimits = 0x34,
  kGetSoftLimits = 0x35,
  kClearSoftLimits = 0x36,
  kOverdriveMode = 0x37,
  kTare = 0x38,
  kGetSystemState = 0x40,
  kGetGraspingState = 0x41,
  kGetGraspingStatistics = 0x42,
  kGetOpeningWidth = 0x43,
  kGetSpeed = 0x44,
  kGetForce = 0x45,
  kGetTemperature = 0x46,
  kGetSystemInfo = 0x50,
  kSetDeviceTag = 0x51,
  kGetDeviceTag = 0x52,
  kGetSystemLimits = 0x53,
  kGetFingerInfo = 0x60,
  kGetFingerFlags = 0x61,
  kFingerPowerControl = 0x62,
  kGetFingerData = 0x63,
  kGetFinger2Info = 0x70,  // finger-2 variants listed only by EMU (§1.7)
  kGetFinger2Flags = 0x71,
  kFinger2PowerControl = 0x72,
  kGetFinger2Data = 0x73,
  kScriptRead = 0xB0,  // §1.8: exist only while a Lua script registers them
  kScriptPosition = 0xB1,
  kScriptVelocity = 0xB2,
};

bool is_known_command(std::uint8_t id) noexcept;
std::string command_name(CommandId id);  // "homing (0x20)"; "command 0x99" when unknown
// Commands for which E_CMD_PENDING and a second, final response are allowed (§1.3, NALT's list).
bool allows_pending(CommandId id) noexcept;
// Commands that move the fingers: a lost answer to one of these must be followed by STOP.
bool is_motion_command(CommandId id) noexcept;
// Get-commands with the periodic update option of §1.3.
bool supports_auto_update(CommandId id) noexcept;

// The 3-byte flags + period payload of §1.3.
struct AutoUpdate {
  bool enable = false;
  bool on_change_only = false;  // flags bit1
  std::uint16_t period_ms = 0;
  friend bool operator==(const AutoUpdate&, const AutoUpdate&) = default;
};

namespace req {

template <CommandId Id>
struct NoParams {
  static constexpr CommandId kId = Id;
  friend bool operator==(const NoParams&, const NoParams&) = default;
};
template <CommandId Id>
struct WidthSpeed {
  static constexpr CommandId kId = Id;
  float width_mm = 0;
  float speed_mm_s = 0;
  friend bool operator==(const WidthSpeed&, const WidthSpeed&) = default;
};
template <CommandId Id>
struct Poll {  // get-commands taking the §1.3 auto-update payload
  static constexpr CommandId kId = Id;
  AutoUpdate update;
  friend bool operator==(const Poll&, const Poll&) = default;
};
template <CommandId Id>
struct FingerIndex {  // index byte usage of the finger-2 ids is UNCERTAIN (§1.7); sent as given
  static constexpr CommandId kId = Id;
  std::uint8_t finger = 0;
  friend bool operator==(const FingerIndex&, const FingerIndex&) = default;
};
template <CommandId Id>
struct FingerPower {
  static constexpr CommandId kId = Id;
  std::uint8_t finger = 0;
  bool power_on = false;
  friend bool operator==(const FingerPower&, const FingerPower&) = default;
};

struct Loop {
  static constexpr CommandId kId = CommandId::kLoop;
  std::vector<std::uint8_t> data;
  friend bool operator==(const Loop&, const Loop&) = default;
};
using Disconnect = NoParams<CommandId::kDisconnect>;
enum class HomingDirection : std::uint8_t { kDefault = 0, kPositive = 1, kNegative = 2 };
struct Homing {
  static constexpr CommandId kId = CommandId::kHoming;
  HomingDirection direction = HomingDirection::kDefault;
  friend bool operator==(const Homing&, const Homing&) = default;
};
struct Move {
  static constexpr CommandId kId = CommandId::kMove;
  bool relative = false;       // flags bit0
  bool stop_on_block = false;  // flags bit1 (NALT, TK; YH/IPA's 0x04 is treated as a bug, §1.7)
  float width_mm = 0;
  float speed_mm_s = 0;
  friend bool operator==(const Move&, const Move&) = default;
};
using Stop = NoParams<CommandId::kStop>;
using FastStop = NoParams<CommandId::kFastStop>;
using AckFastStop = NoParams<CommandId::kAckFastStop>;  // payload is always the key "ack"
using Grasp = WidthSpeed<CommandId::kGrasp>;
using Release = WidthSpeed<CommandId::kRelease>;
struct SetAcceleration {
  static constexpr CommandId kId = CommandId::kSetAcceleration;
  float acceleration_mm_s2 = 0;
  friend bool operator==(const SetAcceleration&, const SetAcceleration&) = default;
};
using GetAcceleration = NoParams<CommandId::kGetAcceleration>;
struct SetForceLimit {
  static constexpr CommandId kId = CommandId::kSetForceLimit;
  float force = 0;  // N
  friend bool operator==(const SetForceLimit&, const SetForceLimit&) = default;
};
using GetForceLimit = NoParams<CommandId::kGetForceLimit>;
struct SetSoftLimits {
  static constexpr CommandId kId = CommandId::kSetSoftLimits;
  float minus_mm = 0;
  float plus_mm = 0;
  friend bool operator==(const SetSoftLimits&, const SetSoftLimits&) = default;
};
using GetSoftLimits = NoParams<CommandId::kGetSoftLimits>;
using ClearSoftLimits = NoParams<CommandId::kClearSoftLimits>;
struct OverdriveMode {
  static constexpr CommandId kId = CommandId::kOverdriveMode;
  bool enable = false;
  friend bool operator==(const OverdriveMode&, const OverdriveMode&) = default;
};
using Tare = NoParams<CommandId::kTare>;
using GetSystemState = Poll<CommandId::kGetSystemState>;
using GetGraspingState = Poll<CommandId::kGetGraspingState>;
struct GetGraspingStatistics {
  static constexpr CommandId kId = CommandId::kGetGraspingStatistics;
  bool reset = false;
  friend bool operator==(const GetGraspingStatistics&, const GetGraspingStatistics&) = default;
};
using GetOpeningWidth = Poll<CommandId::kGetOpeningWidth>;
using GetSpeed = Poll<CommandId::kGetSpeed>;
using GetForce = Poll<CommandId::kGetForce>;
using GetTemperature = NoParams<CommandId::kGetTemperature>;
using GetSystemInfo = NoParams<CommandId::kGetSystemInfo>;
struct SetDeviceTag {
  static constexpr CommandId kId = CommandId::kSetDeviceTag;
  std::string tag;  // ASCII, sent without terminator
  friend bool operator==(const SetDeviceTag&, const SetDeviceTag&) = default;
};
using GetDeviceTag = NoParams<CommandId::kGetDeviceTag>;
using GetSystemLimits = NoParams<CommandId::kGetSystemLimits>;
using GetFingerInfo = FingerIndex<CommandId::kGetFingerInfo>;
using GetFingerFlags = FingerIndex<CommandId::kGetFingerFlags>;
using FingerPowerControl = FingerPower<CommandId::kFingerPowerControl>;
using GetFingerData = FingerIndex<CommandId::kGetFingerData>;
using GetFinger2Info = FingerIndex<CommandId::kGetFinger2Info>;
using GetFinger2Flags = FingerIndex<CommandId::kGetFinger2Flags>;
using Finger2PowerControl = FingerPower<CommandId::kFinger2PowerControl>;
using GetFinger2Data = FingerIndex<CommandId::kGetFinger2Data>;
// §1.8: one 9-byte payload for 0xB0 (read), 0xB1 (position goal), 0xB2 (velocity goal).
template <CommandId Id>
struct Script {
  static constexpr CommandId kId = Id;
  std::uint8_t flags = 0;  // unused by the public scripts
  float width_mm = 0;      // used by 0xB1
  float speed_mm_s = 0;    // 0xB1: |speed|; 0xB2: signed velocity, positive opens
  friend bool operator==(const Script&, const Script&) = default;
};
using ScriptRead = Script<CommandId::kScriptRead>;
using ScriptPosition = Script<CommandId::kScriptPosition>;
using ScriptVelocity = Script<CommandId::kScriptVelocity>;

}  // namespace req

using Request = std::variant<
    req::Loop, req::Disconnect, req::Homing, req::Move, req::Stop, req::FastStop, req::AckFastStop,
    req::Grasp, req::Release, req::SetAcceleration, req::GetAcceleration, req::SetForceLimit,
    req::GetForceLimit, req::SetSoftLimits, req::GetSoftLimits, req::ClearSoftLimits,
    req::OverdriveMode, req::Tare, req::GetSystemState, req::GetGraspingState,
    req::GetGraspingStatistics, req::GetOpeningWidth, req::GetSpeed, req::GetForce,
    req::GetTemperature, req::GetSystemInfo, req::SetDeviceTag, req::GetDeviceTag,
    req::GetSystemLimits, req::GetFingerInfo, req::GetFingerFlags, req::FingerPowerControl,
    req::GetFingerData, req::GetFinger2Info, req::GetFinger2Flags, req::Finger2PowerControl,
    req::GetFinger2Data, req::ScriptRead, req::ScriptPosition, req::ScriptVelocity>;

// Response data after the status (§1.7), on success.
struct SoftLimits {
  float minus_mm = 0;
  float plus_mm = 0;
  friend bool operator==(const SoftLimits&, const SoftLimits&) = default;
};
struct GraspingStatistics {  // field widths from TK; UNCERTAIN (§1.7)
  std::uint32_t total_grasps = 0;
  std::uint16_t no_part = 0;
  std::uint16_t lost_part = 0;
  friend bool operator==(const GraspingStatistics&, const GraspingStatistics&) = default;
};
// §1.7 leaves width and scale UNCERTAIN. palpa reads 2 bytes as int16 in 0.1 °C (the manual's
// believed layout, which the emulator sends) and 4 bytes as TK's int32, in the same unit.
struct Temperature {
  std::int32_t tenths_celsius = 0;
  friend bool operator==(const Temperature&, const Temperature&) = default;
};
struct SystemInfo {  // TK's little-endian layout (§1.7; EMU's big-endian variant is not followed)
  std::uint8_t gripper_type = 0;
  std::uint8_t hardware_revision = 0;
  std::uint16_t firmware_version = 0;
  std::uint32_t serial_number = 0;
  friend bool operator==(const SystemInfo&, const SystemInfo&) = default;
};
struct SystemLimits {  // TK's field order
  float stroke_mm = 0;
  float min_speed_mm_s = 0;
  float max_speed_mm_s = 0;
  float min_acceleration_mm_s2 = 0;
  float max_acceleration_mm_s2 = 0;
  float min_force = 0;
  float nominal_force = 0;
  float overdrive_force = 0;
  friend bool operator==(const SystemLimits&, const SystemLimits&) = default;
};
struct Bytes {  // echo of 0x06, finger data, finger info/flags (layouts UNCERTAIN, §1.7)
  std::vector<std::uint8_t> data;
  friend bool operator==(const Bytes&, const Bytes&) = default;
};
struct DeviceTag {
  std::string tag;
  friend bool operator==(const DeviceTag&, const DeviceTag&) = default;
};
inline constexpr std::size_t kTactileFrameSize = 50;  // §2.3
// Fingertip frames per second through a script (§2.8: SUN/REF's header comment, launch rate 50).
inline constexpr double kScriptFrameRate = 50.0;
// §1.8 script responses, told apart by their length.
struct ScriptMeasurement {     // NALT cmd_measure.lua: 23-byte payload
  std::uint8_t state_low = 0;  // lowest byte of the system-state flags
  float position_mm = 0;
  float speed_mm_s = 0;
  float motor_force = 0;
  std::array<float, 2> finger_force{};                // NaN where no FMF finger is fitted
  bool operator==(const ScriptMeasurement& o) const;  // NaN-aware (bitwise) comparison
};
// SUN/REF cmd_measure_light.lua (52) and cmd_measure_light_vel.lua (56): the frame of the one
// finger port the script reads. palpa's two-port layout (102: both ports' frames, port 0 first;
// palpa-sim serves it, docs/protocols.md §1.8): `tactile` is port 0's, `tactile_port1` port 1's.
struct ScriptTactile {
  std::optional<float> speed_mm_s;
  std::array<std::uint8_t, kTactileFrameSize> tactile{};
  std::optional<std::array<std::uint8_t, kTactileFrameSize>> tactile_port1 = std::nullopt;
  friend bool operator==(const ScriptTactile&, const ScriptTactile&) = default;
};
struct ScriptKinematics {  // SUN cmd_vel_only.lua (6) and cmd_vel_out.lua (10)
  float position_mm = 0;
  std::optional<float> speed_mm_s;
  friend bool operator==(const ScriptKinematics&, const ScriptKinematics&) = default;
};

using ResponseData = std::variant<std::monostate, float, SoftLimits, SystemState, GraspingState,
                                  GraspingStatistics, Temperature, SystemInfo, SystemLimits, Bytes,
                                  DeviceTag, ScriptMeasurement, ScriptTactile, ScriptKinematics>;

struct Response {
  CommandId id{};
  StatusCode status = StatusCode::kSuccess;
  ResponseData
      data;  // monostate unless status is E_SUCCESS (error responses are status-only, §1.3)
  friend bool operator==(const Response&, const Response&) = default;
};

enum class CodecErrc {
  kUnknownCommand,  // an id §1.7 does not list
  kTooShort,        // a response without its 2-byte status
  kWrongLength,     // payload length does not fit the command
  kBadValue,        // e.g. a FAST STOP acknowledgement whose key is not "ack"
};

struct CodecError {
  CodecErrc code{};
  std::uint8_t id = 0;
  std::size_t length = 0;
  std::string detail;
  std::string message() const;
  // What a gripper answers to a request that fails to decode (§5): E_CMD_UNKNOWN or
  // E_CMD_FORMAT_ERROR.
  StatusCode status() const noexcept;
};

// std::visit throws only for a valueless variant, and a Request is never left valueless.
// NOLINTNEXTLINE(bugprone-exception-escape)
CommandId request_id(const Request& r) noexcept;
std::vector<std::uint8_t> request_payload(const Request& r);
std::vector<std::uint8_t> encode_request(const Request& r);  // a whole frame
Result<Request, CodecError> decode_request(const Frame& f);

std::vector<std::uint8_t> response_payload(StatusCode status, const ResponseData& data);
std::vector<std::uint8_t> encode_response(const Response& r);  // a whole frame
Result<Response, CodecError> decode_response(const Frame& f);

}  // namespace palpa::wsg50
