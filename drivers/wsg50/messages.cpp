// Encoding and decoding of every WSG 50 command (messages.hpp). Longer than palpa's ~500 lines on
// purpose: it is one table, a request encoder and a response decoder per command of protocols.md
// §1.7 and the script commands of §1.8; splitting it would only scatter the table.
#include "drivers/wsg50/messages.hpp"

#include <algorithm>
#include <bit>
#include <climits>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "palpa/byte_order.hpp"

namespace palpa::wsg50 {
namespace {

// Little-endian writer and reader (§1.2: every multi-byte number is LE, floats are binary32 LE).
struct Writer {
  std::vector<std::uint8_t> out;
  void u8(std::uint8_t v) { out.push_back(v); }
  void u16(std::uint16_t v) { append_le16(out, v); }
  void u32(std::uint32_t v) { append_le32(out, v); }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void bytes(std::span<const std::uint8_t> b) { out.insert(out.end(), b.begin(), b.end()); }
};

struct Reader {
  std::span<const std::uint8_t> in;
  std::size_t pos = 0;
  std::uint8_t u8() { return in[pos++]; }
  std::uint16_t u16() {
    const std::uint16_t v = load_le16(in.data() + pos);
    pos += 2;
    return v;
  }
  std::uint32_t u32() {
    const std::uint32_t v = load_le32(in.data() + pos);
    pos += 4;
    return v;
  }
  float f32() { return std::bit_cast<float>(u32()); }
};

constexpr std::array<std::uint8_t, 3> kAckKey = {'a', 'c', 'k'};  // §1.7, 0x24

struct CommandInfo {
  std::uint8_t id;
  const char* name;
};
constexpr CommandInfo kCommands[] = {
    {0x06, "loop"},
    {0x07, "disconnect"},
    {0x20, "homing"},
    {0x21, "move"},
    {0x22, "stop"},
    {0x23, "fast stop"},
    {0x24, "acknowledge fast stop"},
    {0x25, "grasp"},
    {0x26, "release"},
    {0x30, "set acceleration"},
    {0x31, "get acceleration"},
    {0x32, "set force limit"},
    {0x33, "get force limit"},
    {0x34, "set soft limits"},
    {0x35, "get soft limits"},
    {0x36, "clear soft limits"},
    {0x37, "overdrive mode"},
    {0x38, "tare"},
    {0x40, "get system state"},
    {0x41, "get grasping state"},
    {0x42, "get grasping statistics"},
    {0x43, "get opening width"},
    {0x44, "get speed"},
    {0x45, "get force"},
    {0x46, "get temperature"},
    {0x50, "get system information"},
    {0x51, "set device tag"},
    {0x52, "get device tag"},
    {0x53, "get system limits"},
    {0x60, "get finger 1 info"},
    {0x61, "get finger 1 flags"},
    {0x62, "finger 1 power control"},
    {0x63, "get finger 1 data"},
    {0x70, "get finger 2 info"},
    {0x71, "get finger 2 flags"},
    {0x72, "finger 2 power control"},
    {0x73, "get finger 2 data"},
    {0xB0, "script read"},
    {0xB1, "script position"},
    {0xB2, "script velocity"},
};

std::string hex2(std::uint8_t v) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  return std::string{"0x"} + kHex[v >> 4] + kHex[v & 0xF];
}

template <class T>
inline constexpr bool kIsNoParams = false;
template <CommandId Id>
inline constexpr bool kIsNoParams<req::NoParams<Id>> = true;
template <class T>
inline constexpr bool kIsWidthSpeed = false;
template <CommandId Id>
inline constexpr bool kIsWidthSpeed<req::WidthSpeed<Id>> = true;
template <class T>
inline constexpr bool kIsPoll = false;
template <CommandId Id>
inline constexpr bool kIsPoll<req::Poll<Id>> = true;
template <class T>
inline constexpr bool kIsFingerIndex = false;
template <CommandId Id>
inline constexpr bool kIsFingerIndex<req::FingerIndex<Id>> = true;
template <class T>
inline constexpr bool kIsFingerPower = false;
template <CommandId Id>
inline constexpr bool kIsFingerPower<req::FingerPower<Id>> = true;
template <class T>
inline constexpr bool kIsScript = false;
template <CommandId Id>
inline constexpr bool kIsScript<req::Script<Id>> = true;

template <class T>
void write_request(Writer& w, const T& r) {
  if constexpr (kIsNoParams<T>) {
    if constexpr (T::kId == CommandId::kAckFastStop) {
      w.bytes(kAckKey);
    }
  } else if constexpr (std::is_same_v<T, req::Loop>) {
    w.bytes(r.data);
  } else if constexpr (std::is_same_v<T, req::Homing>) {
    w.u8(static_cast<std::uint8_t>(r.direction));
  } else if constexpr (std::is_same_v<T, req::Move>) {
    w.u8(static_cast<std::uint8_t>((r.relative ? 0x01U : 0U) | (r.stop_on_block ? 0x02U : 0U)));
    w.f32(r.width_mm);
    w.f32(r.speed_mm_s);
  } else if constexpr (kIsWidthSpeed<T>) {
    w.f32(r.width_mm);
    w.f32(r.speed_mm_s);
  } else if constexpr (std::is_same_v<T, req::SetAcceleration>) {
    w.f32(r.acceleration_mm_s2);
  } else if constexpr (std::is_same_v<T, req::SetForceLimit>) {
    w.f32(r.force);
  } else if constexpr (std::is_same_v<T, req::SetSoftLimits>) {
    w.f32(r.minus_mm);
    w.f32(r.plus_mm);
  } else if constexpr (std::is_same_v<T, req::OverdriveMode>) {
    w.u8(r.enable ? 1 : 0);
  } else if constexpr (kIsPoll<T>) {
    w.u8(static_cast<std::uint8_t>((r.update.enable ? 0x01U : 0U) |
                                   (r.update.on_change_only ? 0x02U : 0U)));
    w.u16(r.update.period_ms);
  } else if constexpr (std::is_same_v<T, req::GetGraspingStatistics>) {
    w.u8(r.reset ? 1 : 0);
  } else if constexpr (std::is_same_v<T, req::SetDeviceTag>) {
    w.bytes(std::span(reinterpret_cast<const std::uint8_t*>(r.tag.data()), r.tag.size()));
  } else if constexpr (kIsFingerIndex<T>) {
    w.u8(r.finger);
  } else if constexpr (kIsFingerPower<T>) {
    w.u8(r.finger);
    w.u8(r.power_on ? 1 : 0);
  } else if constexpr (kIsScript<T>) {
    w.u8(r.flags);
    w.f32(r.width_mm);
    w.f32(r.speed_mm_s);
  } else {
    static_assert(sizeof(T) == 0, "request without an encoder");
  }
}

// The payload length a request must have; nullopt when any length is valid.
template <class T>
constexpr std::optional<std::size_t> request_length() {
  if constexpr (kIsNoParams<T>) {
    return T::kId == CommandId::kAckFastStop ? 3 : 0;
  } else if constexpr (std::is_same_v<T, req::Loop> || std::is_same_v<T, req::SetDeviceTag>) {
    return std::nullopt;
  } else if constexpr (std::is_same_v<T, req::Homing> || std::is_same_v<T, req::OverdriveMode> ||
                       std::is_same_v<T, req::GetGraspingStatistics> || kIsFingerIndex<T>) {
    return 1;
  } else if constexpr (std::is_same_v<T, req::Move> || kIsScript<T>) {
    return 9;
  } else if constexpr (kIsWidthSpeed<T> || std::is_same_v<T, req::SetSoftLimits>) {
    return 8;
  } else if constexpr (std::is_same_v<T, req::SetAcceleration> ||
                       std::is_same_v<T, req::SetForceLimit>) {
    return 4;
  } else if constexpr (kIsPoll<T>) {
    return 3;
  } else if constexpr (kIsFingerPower<T>) {
    return 2;
  } else {
    static_assert(sizeof(T) == 0, "request without a length");
  }
}

template <class T>
Result<Request, CodecError> read_request(const Frame& f) {
  if (const auto want = request_length<T>(); want && f.payload.size() != *want) {
    return fail(CodecError{CodecErrc::kWrongLength, f.id, f.payload.size(),
                           "expected " + std::to_string(*want) + " payload bytes"});
  }
  Reader r{f.payload};
  T out{};
  if constexpr (kIsNoParams<T>) {
    if constexpr (T::kId == CommandId::kAckFastStop) {
      if (!std::equal(kAckKey.begin(), kAckKey.end(), f.payload.begin())) {
        return fail(CodecError{CodecErrc::kBadValue, f.id, f.payload.size(), "key is not \"ack\""});
      }
    }
  } else if constexpr (std::is_same_v<T, req::Loop>) {
    out.data = f.payload;
  } else if constexpr (std::is_same_v<T, req::Homing>) {
    out.direction = static_cast<req::HomingDirection>(r.u8());
  } else if constexpr (std::is_same_v<T, req::Move>) {
    const std::uint8_t flags = r.u8();
    out.relative = (flags & 0x01U) != 0;
    out.stop_on_block = (flags & 0x02U) != 0;
    out.width_mm = r.f32();
    out.speed_mm_s = r.f32();
  } else if constexpr (kIsWidthSpeed<T>) {
    out.width_mm = r.f32();
    out.speed_mm_s = r.f32();
  } else if constexpr (std::is_same_v<T, req::SetAcceleration>) {
    out.acceleration_mm_s2 = r.f32();
  } else if constexpr (std::is_same_v<T, req::SetForceLimit>) {
    out.force = r.f32();
  } else if constexpr (std::is_same_v<T, req::SetSoftLimits>) {
    out.minus_mm = r.f32();
    out.plus_mm = r.f32();
  } else if constexpr (std::is_same_v<T, req::OverdriveMode>) {
    out.enable = (r.u8() & 0x01U) != 0;
  } else if constexpr (kIsPoll<T>) {
    const std::uint8_t flags = r.u8();
    out.update.enable = (flags & 0x01U) != 0;
    out.update.on_change_only = (flags & 0x02U) != 0;
    out.update.period_ms = r.u16();
  } else if constexpr (std::is_same_v<T, req::GetGraspingStatistics>) {
    out.reset = (r.u8() & 0x01U) != 0;
  } else if constexpr (std::is_same_v<T, req::SetDeviceTag>) {
    out.tag.assign(f.payload.begin(), f.payload.end());
  } else if constexpr (kIsFingerIndex<T>) {
    out.finger = r.u8();
  } else if constexpr (kIsFingerPower<T>) {
    out.finger = r.u8();
    out.power_on = (r.u8() & 0x01U) != 0;
  } else if constexpr (kIsScript<T>) {
    out.flags = r.u8();
    out.width_mm = r.f32();
    out.speed_mm_s = r.f32();
  }
  return Request{std::move(out)};
}

using RequestReader = Result<Request, CodecError> (*)(const Frame&);

template <std::size_t... I>
constexpr std::array<RequestReader, 256> make_readers(std::index_sequence<I...>) {
  std::array<RequestReader, 256> table{};
  ((table[static_cast<std::uint8_t>(std::variant_alternative_t<I, Request>::kId)] =
        &read_request<std::variant_alternative_t<I, Request>>),
   ...);
  return table;
}
constexpr auto kRequestReaders =
    make_readers(std::make_index_sequence<std::variant_size_v<Request>>{});

Result<ResponseData, CodecError> wrong_length(const Frame& f, const char* want) {
  return fail(
      CodecError{CodecErrc::kWrongLength, f.id, f.payload.size(), std::string("expected ") + want});
}

// Success data of a response, by command (§1.7, §1.8).
Result<ResponseData, CodecError> read_data(const Frame& f) {
  const auto data = std::span(f.payload).subspan(2);
  Reader r{data};
  const std::size_t n = data.size();
  switch (static_cast<CommandId>(f.id)) {
    case CommandId::kLoop:
    case CommandId::kGetFingerInfo:
    case CommandId::kGetFingerFlags:
    case CommandId::kGetFingerData:
    case CommandId::kGetFinger2Info:
    case CommandId::kGetFinger2Flags:
    case CommandId::kGetFinger2Data:
      return ResponseData{Bytes{{data.begin(), data.end()}}};
    case CommandId::kGetDeviceTag:
      return ResponseData{DeviceTag{{data.begin(), data.end()}}};
    case CommandId::kGetAcceleration:
    case CommandId::kGetForceLimit:
    case CommandId::kGetOpeningWidth:
    case CommandId::kGetSpeed:
    case CommandId::kGetForce:
      if (n != 4) {
        return wrong_length(f, "a status and one float");
      }
      return ResponseData{r.f32()};
    case CommandId::kGetSoftLimits:
      if (n != 8) {
        return wrong_length(f, "a status and two floats");
      }
      return ResponseData{SoftLimits{r.f32(), r.f32()}};
    case CommandId::kGetSystemState:
      if (n != 4) {
        return wrong_length(f, "a status and uint32 flags");
      }
      return ResponseData{SystemState{r.u32()}};
    case CommandId::kGetGraspingState:
      if (n != 1) {
        return wrong_length(f, "a status and one state byte");
      }
      return ResponseData{static_cast<GraspingState>(r.u8())};
    case CommandId::kGetGraspingStatistics:
      if (n != 8) {
        return wrong_length(f, "a status and 8 bytes of counters");
      }
      return ResponseData{GraspingStatistics{r.u32(), r.u16(), r.u16()}};
    case CommandId::kGetTemperature:
      if (n == 2) {
        return ResponseData{Temperature{static_cast<std::int16_t>(r.u16())}};
      }
      if (n == 4) {
        return ResponseData{Temperature{static_cast<std::int32_t>(r.u32())}};
      }
      return wrong_length(f, "a status and a 2- or 4-byte temperature");
    case CommandId::kGetSystemInfo: {
      if (n != 8) {
        return wrong_length(f, "a status and 8 bytes of system information");
      }
      SystemInfo info;
      info.gripper_type = r.u8();
      info.hardware_revision = r.u8();
      info.firmware_version = r.u16();
      info.serial_number = r.u32();
      return ResponseData{info};
    }
    case CommandId::kGetSystemLimits: {
      if (n != 32) {
        return wrong_length(f, "a status and 8 floats");
      }
      SystemLimits l;
      l.stroke_mm = r.f32();
      l.min_speed_mm_s = r.f32();
      l.max_speed_mm_s = r.f32();
      l.min_acceleration_mm_s2 = r.f32();
      l.max_acceleration_mm_s2 = r.f32();
      l.min_force = r.f32();
      l.nominal_force = r.f32();
      l.overdrive_force = r.f32();
      return ResponseData{l};
    }
    case CommandId::kScriptRead:
    case CommandId::kScriptPosition:
    case CommandId::kScriptVelocity: {
      // §1.8: the layout depends on the script running on the gripper; the lengths differ.
      if (n == 21) {
        ScriptMeasurement m;
        m.state_low = r.u8();
        m.position_mm = r.f32();
        m.speed_mm_s = r.f32();
        m.motor_force = r.f32();
        m.finger_force = {r.f32(), r.f32()};
        return ResponseData{m};
      }
      if (n == kTactileFrameSize || n == kTactileFrameSize + 4) {
        ScriptTactile t;
        if (n == kTactileFrameSize + 4) {
          t.speed_mm_s = r.f32();
        }
        std::memcpy(t.tactile.data(), data.data() + r.pos, kTactileFrameSize);
        return ResponseData{t};
      }
      if (n == 2 * kTactileFrameSize) {  // palpa's two-port layout: port 0, then port 1
        ScriptTactile t;
        std::memcpy(t.tactile.data(), data.data() + r.pos, kTactileFrameSize);
        t.tactile_port1.emplace();
        std::memcpy(t.tactile_port1->data(), data.data() + r.pos + kTactileFrameSize,
                    kTactileFrameSize);
        return ResponseData{t};
      }
      if (n == 4 || n == 8) {
        ScriptKinematics k;
        k.position_mm = r.f32();
        if (n == 8) {
          k.speed_mm_s = r.f32();
        }
        return ResponseData{k};
      }
      return wrong_length(f, "a script response of 6, 10, 23, 52, 56 or 102 bytes");
    }
    default:
      if (n != 0) {
        return wrong_length(f, "a status only");
      }
      return ResponseData{};
  }
}

}  // namespace

bool ScriptMeasurement::operator==(const ScriptMeasurement& o) const {
  const auto bits = [](float v) { return std::bit_cast<std::uint32_t>(v); };
  return state_low == o.state_low && bits(position_mm) == bits(o.position_mm) &&
         bits(speed_mm_s) == bits(o.speed_mm_s) && bits(motor_force) == bits(o.motor_force) &&
         bits(finger_force[0]) == bits(o.finger_force[0]) &&
         bits(finger_force[1]) == bits(o.finger_force[1]);
}

bool is_known_command(std::uint8_t id) noexcept {
  return kRequestReaders[id] != nullptr;
}

std::string command_name(CommandId id) {
  const auto raw = static_cast<std::uint8_t>(id);
  for (const auto& c : kCommands) {
    if (c.id == raw) {
      return std::string(c.name) + " (" + hex2(raw) + ")";
    }
  }
  return "command " + hex2(raw);
}

bool allows_pending(CommandId id) noexcept {
  switch (id) {
    case CommandId::kHoming:
    case CommandId::kMove:
    case CommandId::kStop:
    case CommandId::kAckFastStop:
    case CommandId::kGrasp:
    case CommandId::kRelease:
    case CommandId::kSetAcceleration:
    case CommandId::kSetForceLimit:
    case CommandId::kTare:
    case CommandId::kScriptRead:
    case CommandId::kScriptPosition:
    case CommandId::kScriptVelocity:
      return true;
    default:
      return false;
  }
}

bool is_motion_command(CommandId id) noexcept {
  switch (id) {
    case CommandId::kHoming:
    case CommandId::kMove:
    case CommandId::kGrasp:
    case CommandId::kRelease:
    case CommandId::kScriptPosition:
    case CommandId::kScriptVelocity:
      return true;
    default:
      return false;
  }
}

bool supports_auto_update(CommandId id) noexcept {
  switch (id) {
    case CommandId::kGetSystemState:
    case CommandId::kGetGraspingState:
    case CommandId::kGetOpeningWidth:
    case CommandId::kGetSpeed:
    case CommandId::kGetForce:
      return true;
    default:
      return false;
  }
}

std::string CodecError::message() const {
  const std::string where =
      command_name(static_cast<CommandId>(id)) + ", payload " + std::to_string(length) + " bytes";
  switch (code) {
    case CodecErrc::kUnknownCommand:
      return "unknown command (" + where + ")";
    case CodecErrc::kTooShort:
      return "response without a status (" + where + ")";
    case CodecErrc::kWrongLength:
      return "wrong payload length (" + where + "; " + detail + ")";
    case CodecErrc::kBadValue:
      return "bad value (" + where + "; " + detail + ")";
  }
  return "codec error (" + where + ")";
}

StatusCode CodecError::status() const noexcept {
  return code == CodecErrc::kUnknownCommand ? StatusCode::kCmdUnknown : StatusCode::kCmdFormatError;
}

// std::visit throws only for a valueless variant, and a Request is never left valueless.
// NOLINTNEXTLINE(bugprone-exception-escape)
CommandId request_id(const Request& r) noexcept {
  return std::visit([](const auto& v) { return std::decay_t<decltype(v)>::kId; }, r);
}

std::vector<std::uint8_t> request_payload(const Request& r) {
  Writer w;
  std::visit([&](const auto& v) { write_request(w, v); }, r);
  return std::move(w.out);
}

std::vector<std::uint8_t> encode_request(const Request& r) {
  return encode_frame(static_cast<std::uint8_t>(request_id(r)), request_payload(r));
}

Result<Request, CodecError> decode_request(const Frame& f) {
  const RequestReader reader = kRequestReaders[f.id];
  if (reader == nullptr) {
    return fail(CodecError{CodecErrc::kUnknownCommand, f.id, f.payload.size(), {}});
  }
  return reader(f);
}

std::vector<std::uint8_t> response_payload(StatusCode status, const ResponseData& data) {
  Writer w;
  w.u16(static_cast<std::uint16_t>(status));
  std::visit(
      [&](const auto& d) {
        using T = std::decay_t<decltype(d)>;
        if constexpr (std::is_same_v<T, float>) {
          w.f32(d);
        } else if constexpr (std::is_same_v<T, SoftLimits>) {
          w.f32(d.minus_mm);
          w.f32(d.plus_mm);
        } else if constexpr (std::is_same_v<T, SystemState>) {
          w.u32(d.bits);
        } else if constexpr (std::is_same_v<T, GraspingState>) {
          w.u8(static_cast<std::uint8_t>(d));
        } else if constexpr (std::is_same_v<T, GraspingStatistics>) {
          w.u32(d.total_grasps);
          w.u16(d.no_part);
          w.u16(d.lost_part);
        } else if constexpr (std::is_same_v<T, Temperature>) {
          const std::int32_t clamped =
              std::clamp<std::int32_t>(d.tenths_celsius, INT16_MIN, INT16_MAX);
          w.u16(static_cast<std::uint16_t>(static_cast<std::int16_t>(clamped)));
        } else if constexpr (std::is_same_v<T, SystemInfo>) {
          w.u8(d.gripper_type);
          w.u8(d.hardware_revision);
          w.u16(d.firmware_version);
          w.u32(d.serial_number);
        } else if constexpr (std::is_same_v<T, SystemLimits>) {
          for (const float v :
               {d.stroke_mm, d.min_speed_mm_s, d.max_speed_mm_s, d.min_acceleration_mm_s2,
                d.max_acceleration_mm_s2, d.min_force, d.nominal_force, d.overdrive_force}) {
            w.f32(v);
          }
        } else if constexpr (std::is_same_v<T, Bytes>) {
          w.bytes(d.data);
        } else if constexpr (std::is_same_v<T, DeviceTag>) {
          w.bytes(std::span(reinterpret_cast<const std::uint8_t*>(d.tag.data()), d.tag.size()));
        } else if constexpr (std::is_same_v<T, ScriptMeasurement>) {
          w.u8(d.state_low);
          w.f32(d.position_mm);
          w.f32(d.speed_mm_s);
          w.f32(d.motor_force);
          w.f32(d.finger_force[0]);
          w.f32(d.finger_force[1]);
        } else if constexpr (std::is_same_v<T, ScriptTactile>) {
          if (d.speed_mm_s) {
            w.f32(*d.speed_mm_s);
          }
          w.bytes(d.tactile);
          if (d.tactile_port1) {
            w.bytes(*d.tactile_port1);
          }
        } else if constexpr (std::is_same_v<T, ScriptKinematics>) {
          w.f32(d.position_mm);
          if (d.speed_mm_s) {
            w.f32(*d.speed_mm_s);
          }
        }
      },
      data);
  return std::move(w.out);
}

std::vector<std::uint8_t> encode_response(const Response& r) {
  return encode_frame(static_cast<std::uint8_t>(r.id), response_payload(r.status, r.data));
}

Result<Response, CodecError> decode_response(const Frame& f) {
  if (!is_known_command(f.id)) {
    return fail(CodecError{CodecErrc::kUnknownCommand, f.id, f.payload.size(), {}});
  }
  if (f.payload.size() < 2) {
    return fail(CodecError{CodecErrc::kTooShort, f.id, f.payload.size(), {}});
  }
  Response out;
  out.id = static_cast<CommandId>(f.id);
  out.status = static_cast<StatusCode>(load_le16(f.payload.data()));
  if (out.status != StatusCode::kSuccess) {
    return out;  // §1.3: error (and pending) responses are status-only
  }
  auto data = read_data(f);
  if (!data) {
    return fail(data.error());
  }
  out.data = std::move(*data);
  return out;
}

}  // namespace palpa::wsg50
