// The FRI codec (codec.hpp): palpa's messages to and from nanopb for the three wire variants of
// protocols.md §3.2. Over ~500 lines because each field's checks sit beside its copy (one job, read
// top to bottom against §3.5/§3.6); splitting by variant would repeat the shared fields.
#include "drivers/fri/codec.hpp"

#include <pb_decode.h>
#include <pb_encode.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <type_traits>

#include "drivers/fri/fri_messages.pb.h"
#include "palpa/byte_order.hpp"

namespace palpa::fri {

const char* to_string(SessionState s) noexcept {
  switch (s) {
    case SessionState::kIdle:
      return "IDLE";
    case SessionState::kMonitoringWait:
      return "MONITORING_WAIT";
    case SessionState::kMonitoringReady:
      return "MONITORING_READY";
    case SessionState::kCommandingWait:
      return "COMMANDING_WAIT";
    case SessionState::kCommandingActive:
      return "COMMANDING_ACTIVE";
  }
  return "?";
}

const char* to_string(Quality q) noexcept {
  switch (q) {
    case Quality::kPoor:
      return "POOR";
    case Quality::kFair:
      return "FAIR";
    case Quality::kGood:
      return "GOOD";
    case Quality::kExcellent:
      return "EXCELLENT";
  }
  return "?";
}

const char* to_string(DecodeError e) noexcept {
  switch (e) {
    case DecodeError::kTooLong:
      return "datagram longer than 1500 bytes";
    case DecodeError::kFramingLength:
      return "2.7 length prefix does not match the datagram";
    case DecodeError::kCrcMismatch:
      return "2.7 CRC-32 mismatch";
    case DecodeError::kMalformed:
      return "malformed protobuf";
    case DecodeError::kMissingRequiredField:
      return "required field missing";
    case DecodeError::kArrayOverLimit:
      return "repeated field above its limit";
    case DecodeError::kStringOverLimit:
      return "string longer than 63 characters";
    case DecodeError::kWrongMessageIdentifier:
      return "wrong message identifier";
    case DecodeError::kArrayCountWrong:
      return "array with a wrong number of values";
    case DecodeError::kEnumOutOfRange:
      return "enum value out of range";
  }
  return "?";
}

const char* to_string(EncodeError e) noexcept {
  switch (e) {
    case EncodeError::kBufferTooSmall:
      return "message does not fit the buffer";
  }
  return "?";
}

namespace {

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) {
      c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    }
    table[n] = c;
  }
  return table;
}
constexpr auto kCrcTable = make_crc_table();

constexpr std::size_t kFrameOverhead = 8;  // 2.7: uint32 length + uint32 CRC

// ---------------------------------------------------------------------------------------------
// Decoding

DecodeError classify(const pb_istream_t& stream) {
  const char* message = PB_GET_ERROR(&stream);
  if (std::strcmp(message, "missing required field") == 0) {
    return DecodeError::kMissingRequiredField;
  }
  if (std::strcmp(message, "array overflow") == 0) {
    return DecodeError::kArrayOverLimit;
  }
  if (std::strcmp(message, "string overflow") == 0 || std::strcmp(message, "bytes overflow") == 0) {
    return DecodeError::kStringOverLimit;
  }
  return DecodeError::kMalformed;
}

// nanopb stores enums in C enum variables without checking their range; reading such a variable as
// its C++ type would be undefined for out-of-range values, so read the storage as an integer.
template <class E>
std::int32_t raw(const E& e) {
  static_assert(sizeof(E) == sizeof(std::int32_t));
  std::int32_t v = 0;
  std::memcpy(&v, &e, sizeof v);
  return v;
}

template <class E>
bool to_enum(std::int32_t v, std::int32_t max, E& out) {
  if (v < 0 || v > max) {
    return false;
  }
  out = static_cast<E>(v);
  return true;
}

// Peels the 2.7 frame (§3.2): length first (rejected before reading), then the CRC, then the
// payload.
Result<std::span<const std::uint8_t>, DecodeError> unframe(std::span<const std::uint8_t> datagram,
                                                           Version version) {
  if (datagram.size() > kMaxDatagramSize) {
    return fail(DecodeError::kTooLong);
  }
  if (!uses_framing(version)) {
    return datagram;
  }
  if (datagram.size() < kFrameOverhead) {
    return fail(DecodeError::kFramingLength);
  }
  const std::uint32_t length = load_le32(datagram.data());
  if (length != datagram.size() - kFrameOverhead) {
    return fail(DecodeError::kFramingLength);
  }
  const auto payload = datagram.subspan(4, length);
  if (crc32(payload) != load_le32(datagram.data() + 4 + length)) {
    return fail(DecodeError::kCrcMismatch);
  }
  return payload;
}

// 0 values = the array is absent; 7 values = present; anything else would shift values across
// messages in the SDK's decoder (§3.3), so it is rejected.
bool joints(bool has, const fri_JointValues& v, std::optional<JointArray>& out) {
  out.reset();
  if (!has || v.value_count == 0) {
    return true;
  }
  if (v.value_count != kJointCount) {
    return false;
  }
  JointArray a{};
  std::copy_n(v.value, kJointCount, a.begin());
  out = a;
  return true;
}

std::size_t transformation_limit(Version version) {
  return uses_schema_2(version) ? 7 : 12;
}

DecodeResult convert(const fri_FRIMonitoringMessage& m, Version version, MonitoringMessage& out) {
  out = MonitoringMessage{};
  out.header = {m.header.messageIdentifier, m.header.sequenceCounter,
                m.header.reflectedSequenceCounter};
  if (out.header.message_id != kMonitoringMessageId) {
    return fail(DecodeError::kWrongMessageIdentifier);
  }
  const bool v2 = uses_schema_2(version);

  if (m.has_robotInfo) {
    const auto& r = m.robotInfo;
    RobotInfo info;
    if (r.has_numberOfJoints) {
      info.joint_count = r.numberOfJoints;
    }
    if (r.has_safetyState) {
      SafetyState s{};
      if (!to_enum(raw(r.safetyState), 3, s)) {
        return fail(DecodeError::kEnumOutOfRange);
      }
      info.safety_state = s;
    }
    if (r.driveState_count != 0) {
      if (r.driveState_count != kJointCount) {
        return fail(DecodeError::kArrayCountWrong);
      }
      std::array<DriveState, kJointCount> drives{};
      for (std::size_t i = 0; i < kJointCount; ++i) {
        if (!to_enum(raw(r.driveState[i]), 2, drives[i])) {
          return fail(DecodeError::kEnumOutOfRange);
        }
      }
      info.drive_state = drives;
    }
    if (r.has_operationMode) {
      OperationMode o{};
      if (!to_enum(raw(r.operationMode), 2, o)) {
        return fail(DecodeError::kEnumOutOfRange);
      }
      info.operation_mode = o;
    }
    if (r.has_controlMode) {
      ControlMode c{};
      if (!to_enum(raw(r.controlMode), 3, c)) {
        return fail(DecodeError::kEnumOutOfRange);
      }
      info.control_mode = c;
    }
    out.robot_info = info;
  }

  if (m.has_monitorData) {
    const auto& d = m.monitorData;
    bool ok =
        joints(d.has_measuredJointPosition, d.measuredJointPosition, out.measured_joint_position) &&
        joints(d.has_measuredTorque, d.measuredTorque, out.measured_torque) &&
        joints(d.has_commandedTorque, d.commandedTorque, out.commanded_torque) &&
        joints(d.has_externalTorque, d.externalTorque, out.external_torque);
    if (!v2) {
      ok = ok && joints(d.has_commandedJointPosition, d.commandedJointPosition,
                        out.commanded_joint_position);
    }
    if (!ok) {
      return fail(DecodeError::kArrayCountWrong);
    }
    if (version == Version::k2_7 && d.has_externalForce && d.externalForce.element_count != 0) {
      if (d.externalForce.element_count != 6) {
        return fail(DecodeError::kArrayCountWrong);
      }
      CartesianArray f{};
      std::copy_n(d.externalForce.element, 6, f.begin());
      out.external_force = f;
    }
    if (v2 && d.has_measuredCartesianPose) {
      const auto& p = d.measuredCartesianPose;
      if (p.matrix_count > 7) {
        return fail(DecodeError::kArrayOverLimit);
      }
      if (p.matrix_count != 7) {
        return fail(DecodeError::kArrayCountWrong);
      }
      QuaternionPose pose{};
      std::copy_n(p.matrix, 7, pose.begin());
      out.measured_cartesian_pose = pose;
    }
    if (v2 && d.has_measuredRedundancyInformation) {
      const std::int32_t s = raw(d.measuredRedundancyInformation.strategy);
      if (s != 0 && s != 4) {
        return fail(DecodeError::kEnumOutOfRange);
      }
      out.measured_redundancy =
          Redundancy{static_cast<std::uint8_t>(s), d.measuredRedundancyInformation.value};
    }
    for (pb_size_t i = 0; i < d.readIORequest_count; ++i) {
      const auto& io = d.readIORequest[i];
      if (raw(io.type) < 0 || raw(io.type) > 2 || raw(io.direction) < 0 || raw(io.direction) > 1) {
        return fail(DecodeError::kEnumOutOfRange);
      }
    }
    out.read_io_count = static_cast<std::uint8_t>(d.readIORequest_count);
    if (d.has_timestamp) {
      out.timestamp = TimeStamp{d.timestamp.sec, d.timestamp.nanosec};
    }
  }

  if (m.has_connectionInfo) {
    const auto& c = m.connectionInfo;
    ConnectionInfo info;
    if (!to_enum(raw(c.sessionState), 4, info.session_state) ||
        !to_enum(raw(c.quality), 3, info.quality)) {
      return fail(DecodeError::kEnumOutOfRange);
    }
    if (c.has_sendPeriod) {
      info.send_period_ms = c.sendPeriod;
    }
    if (c.has_receiveMultiplier) {
      info.receive_multiplier = c.receiveMultiplier;
    }
    out.connection_info = info;
  }

  if (m.has_ipoData) {
    const auto& i = m.ipoData;
    if (!joints(i.has_jointPosition, i.jointPosition, out.ipo_joint_position)) {
      return fail(DecodeError::kArrayCountWrong);
    }
    if (i.has_clientCommandMode) {
      ClientCommandMode mode{};
      if (!to_enum(raw(i.clientCommandMode), v2 ? 4 : 3, mode)) {
        return fail(DecodeError::kEnumOutOfRange);
      }
      out.client_command_mode = mode;
    }
    if (i.has_overlayType) {
      OverlayType o{};
      if (!to_enum(raw(i.overlayType), 2, o)) {
        return fail(DecodeError::kEnumOutOfRange);
      }
      out.overlay_type = o;
    }
    if (i.has_trackingPerformance) {
      out.tracking_performance = i.trackingPerformance;
    }
    if (v2 && i.has_cartesianPose && i.cartesianPose.matrix_count > 7) {
      return fail(DecodeError::kArrayOverLimit);
    }
  }

  for (pb_size_t k = 0; k < m.requestedTransformations_count; ++k) {
    if (m.requestedTransformations[k].matrix_count > transformation_limit(version)) {
      return fail(DecodeError::kArrayOverLimit);
    }
  }
  out.requested_transformation_count = static_cast<std::uint8_t>(m.requestedTransformations_count);
  return {};
}

DecodeResult convert(const fri_FRICommandMessage& m, Version version, CommandMessage& out) {
  out = CommandMessage{};
  out.header = {m.header.messageIdentifier, m.header.sequenceCounter,
                m.header.reflectedSequenceCounter};
  if (out.header.message_id != kCommandMessageId) {
    return fail(DecodeError::kWrongMessageIdentifier);
  }
  if (!m.has_commandData) {
    return {};
  }
  const auto& d = m.commandData;
  if (!joints(d.has_jointPosition, d.jointPosition, out.joint_position) ||
      !joints(d.has_jointTorque, d.jointTorque, out.joint_torque)) {
    return fail(DecodeError::kArrayCountWrong);
  }
  if (d.has_cartesianWrenchFeedForward && d.cartesianWrenchFeedForward.element_count != 0) {
    if (d.cartesianWrenchFeedForward.element_count != 6) {
      return fail(DecodeError::kArrayCountWrong);
    }
    CartesianArray w{};
    std::copy_n(d.cartesianWrenchFeedForward.element, 6, w.begin());
    out.wrench = w;
  }
  for (pb_size_t k = 0; k < d.commandedTransformations_count; ++k) {
    if (d.commandedTransformations[k].matrix_count > transformation_limit(version)) {
      return fail(DecodeError::kArrayOverLimit);
    }
  }
  if (uses_schema_2(version) && d.has_cartesianPose && d.cartesianPose.matrix_count > 7) {
    return fail(DecodeError::kArrayOverLimit);
  }
  return {};
}

template <class PbMessage, class Message>
DecodeResult decode(std::span<const std::uint8_t> datagram, Version version,
                    const pb_msgdesc_t* fields, Message& out) {
  auto payload = unframe(datagram, version);
  if (!payload) {
    return fail(payload.error());
  }
  // Stack storage of a few kB: nanopb resets it to the defaults before decoding (§3.3).
  PbMessage message{};
  pb_istream_t stream = pb_istream_from_buffer(payload->data(), payload->size());
  if (!pb_decode(&stream, fields, &message)) {
    return fail(classify(stream));
  }
  return convert(message, version, out);
}

// ---------------------------------------------------------------------------------------------
// Encoding: fields in ascending tag order, required fields always, optional ones when set (§3.3).

using Stream = pb_ostream_t;

bool put_varint(Stream* s, std::uint32_t field, std::uint64_t v) {
  return pb_encode_tag(s, PB_WT_VARINT, field) && pb_encode_varint(s, v);
}

// int32 and enums: a negative value is sign-extended to a 10-byte varint, as protobuf does.
bool put_int(Stream* s, std::uint32_t field, std::int64_t v) {
  return put_varint(s, field, static_cast<std::uint64_t>(v));
}

bool put_double(Stream* s, std::uint32_t field, double v) {
  return pb_encode_tag(s, PB_WT_64BIT, field) && pb_encode_fixed64(s, &v);
}

bool put_doubles(Stream* s, std::uint32_t field, std::span<const double> values, bool packed) {
  if (packed) {
    if (!pb_encode_tag(s, PB_WT_STRING, field) || !pb_encode_varint(s, 8 * values.size())) {
      return false;
    }
    for (const double& v : values) {
      if (!pb_encode_fixed64(s, &v)) {
        return false;
      }
    }
    return true;
  }
  return std::all_of(values.begin(), values.end(),
                     [&](double v) { return put_double(s, field, v); });
}

// A submessage: its body is written once into a sizing stream for the length prefix, then for real.
template <class Body>
bool put_message(Stream* s, std::uint32_t field, const Body& body) {
  Stream sizing = PB_OSTREAM_SIZING;
  if (!body(&sizing)) {
    return false;
  }
  const std::size_t length = sizing.bytes_written;
  if (!pb_encode_tag(s, PB_WT_STRING, field) || !pb_encode_varint(s, length)) {
    return false;
  }
  const std::size_t before = s->bytes_written;
  return body(s) && s->bytes_written - before == length;
}

bool put_header(Stream* s, const Header& h) {
  return put_message(s, 1, [&](Stream* t) {
    return put_varint(t, 1, h.message_id) && put_varint(t, 2, h.sequence) &&
           put_varint(t, 3, h.reflected_sequence);
  });
}

bool put_joints(Stream* s, std::uint32_t field, const std::optional<JointArray>& q,
                JointArrayEncoding e) {
  if (!q) {
    return true;
  }
  return put_message(
      s, field, [&](Stream* t) { return put_doubles(t, 1, *q, e == JointArrayEncoding::kPacked); });
}

bool put_cartesian(Stream* s, std::uint32_t field, const std::optional<CartesianArray>& v) {
  if (!v) {
    return true;
  }
  return put_message(s, field,
                     [&](Stream* t) { return put_doubles(t, 1, *v, true); });  // packed, §3.3
}

bool put_robot_info(Stream* s, const RobotInfo& r, JointArrayEncoding e) {
  return put_message(s, 2, [&](Stream* t) {
    bool ok = true;
    if (r.joint_count) {
      ok = ok && put_int(t, 1, *r.joint_count);
    }
    if (r.safety_state) {
      ok = ok && put_int(t, 2, static_cast<std::int64_t>(*r.safety_state));
    }
    if (r.drive_state) {
      if (e == JointArrayEncoding::kPacked) {
        ok = ok && pb_encode_tag(t, PB_WT_STRING, 5) &&
             pb_encode_varint(t, kJointCount);  // values < 128
        for (const DriveState d : *r.drive_state) {
          ok = ok && pb_encode_varint(t, static_cast<std::uint64_t>(d));
        }
      } else {
        for (const DriveState d : *r.drive_state) {
          ok = ok && put_int(t, 5, static_cast<std::int64_t>(d));
        }
      }
    }
    if (r.operation_mode) {
      ok = ok && put_int(t, 6, static_cast<std::int64_t>(*r.operation_mode));
    }
    if (r.control_mode) {
      ok = ok && put_int(t, 7, static_cast<std::int64_t>(*r.control_mode));
    }
    return ok;
  });
}

bool has_monitor_data(const MonitoringMessage& m) {
  return m.measured_joint_position || m.measured_torque || m.commanded_joint_position ||
         m.commanded_torque || m.external_torque || m.external_force || m.measured_cartesian_pose ||
         m.measured_redundancy || m.timestamp;
}

bool put_monitoring(Stream* s, const MonitoringMessage& m, Version version, JointArrayEncoding e) {
  const bool v2 = uses_schema_2(version);
  bool ok = put_header(s, m.header);
  if (m.robot_info) {
    ok = ok && put_robot_info(s, *m.robot_info, e);
  }
  if (has_monitor_data(m)) {
    ok = ok && put_message(s, 3, [&](Stream* t) {
           bool k = put_joints(t, 1, m.measured_joint_position, e) &&
                    put_joints(t, 2, m.measured_torque, e);
           if (!v2) {
             k = k && put_joints(t, 3, m.commanded_joint_position, e);
           }
           k = k && put_joints(t, 4, m.commanded_torque, e) &&
               put_joints(t, 5, m.external_torque, e);
           if (version == Version::k2_7) {
             k = k && put_cartesian(t, 6, m.external_force);
           }
           if (v2 && m.measured_cartesian_pose) {
             k = k && put_message(t, 9, [&](Stream* u) {
                   return pb_encode_tag(u, PB_WT_STRING, 1) &&
                          pb_encode_varint(u, 0) &&  // name "" (required)
                          put_doubles(u, 2, *m.measured_cartesian_pose, true);
                 });
           }
           if (v2 && m.measured_redundancy) {
             k = k && put_message(t, 10, [&](Stream* u) {
                   return put_int(u, 1, m.measured_redundancy->strategy) &&
                          put_double(u, 2, m.measured_redundancy->value);
                 });
           }
           if (m.timestamp) {
             k = k && put_message(t, 15, [&](Stream* u) {
                   return put_varint(u, 1, m.timestamp->sec) &&
                          put_varint(u, 2, m.timestamp->nanosec);
                 });
           }
           return k;
         });
  }
  if (m.connection_info) {
    const auto& c = *m.connection_info;
    ok = ok && put_message(s, 4, [&](Stream* t) {
           bool k = put_int(t, 1, static_cast<std::int64_t>(c.session_state)) &&
                    put_int(t, 2, static_cast<std::int64_t>(c.quality));
           if (c.send_period_ms) {
             k = k && put_varint(t, 3, *c.send_period_ms);
           }
           if (c.receive_multiplier) {
             k = k && put_varint(t, 4, *c.receive_multiplier);
           }
           return k;
         });
  }
  if (m.ipo_joint_position || m.client_command_mode || m.overlay_type || m.tracking_performance) {
    ok = ok && put_message(s, 5, [&](Stream* t) {
           bool k = put_joints(t, 1, m.ipo_joint_position, e);
           if (m.client_command_mode) {
             k = k && put_int(t, 10, static_cast<std::int64_t>(*m.client_command_mode));
           }
           if (m.overlay_type) {
             k = k && put_int(t, 11, static_cast<std::int64_t>(*m.overlay_type));
           }
           if (m.tracking_performance) {
             k = k && put_double(t, 12, *m.tracking_performance);
           }
           return k;
         });
  }
  return ok;
}

bool put_command(Stream* s, const CommandMessage& m, JointArrayEncoding e) {
  bool ok = put_header(s, m.header);
  if (m.joint_position || m.wrench || m.joint_torque) {
    ok = ok && put_message(s, 2, [&](Stream* t) {
           return put_joints(t, 1, m.joint_position, e) && put_cartesian(t, 2, m.wrench) &&
                  put_joints(t, 3, m.joint_torque, e);
         });
  }
  return ok;
}

template <class Body>
EncodeResult encode(Version version, std::span<std::uint8_t> out, const Body& body) {
  const std::size_t capacity = std::min(out.size(), kMaxDatagramSize);
  const std::size_t overhead = uses_framing(version) ? kFrameOverhead : 0;
  if (capacity < overhead) {
    return fail(EncodeError::kBufferTooSmall);
  }
  std::uint8_t* payload = out.data() + (overhead != 0 ? 4 : 0);
  Stream stream = pb_ostream_from_buffer(payload, capacity - overhead);
  if (!body(&stream)) {
    return fail(EncodeError::kBufferTooSmall);
  }
  const std::size_t length = stream.bytes_written;
  if (overhead == 0) {
    return length;
  }
  store_le32(out.data(), static_cast<std::uint32_t>(length));
  store_le32(payload + length, crc32({payload, length}));
  return length + overhead;
}

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept {
  std::uint32_t c = 0xFFFFFFFFU;
  for (const std::uint8_t b : bytes) {
    c = kCrcTable[(c ^ b) & 0xFFU] ^ (c >> 8);
  }
  return c ^ 0xFFFFFFFFU;
}

DecodeResult decode_monitoring(std::span<const std::uint8_t> datagram, Version version,
                               MonitoringMessage& out) noexcept {
  return decode<fri_FRIMonitoringMessage>(datagram, version, fri_FRIMonitoringMessage_fields, out);
}

DecodeResult decode_command(std::span<const std::uint8_t> datagram, Version version,
                            CommandMessage& out) noexcept {
  return decode<fri_FRICommandMessage>(datagram, version, fri_FRICommandMessage_fields, out);
}

EncodeResult encode_monitoring(const MonitoringMessage& message, Version version,
                               JointArrayEncoding joints, std::span<std::uint8_t> out) noexcept {
  return encode(version, out,
                [&](Stream* s) { return put_monitoring(s, message, version, joints); });
}

EncodeResult encode_command(const CommandMessage& message, Version version,
                            std::span<std::uint8_t> out, JointArrayEncoding joints) noexcept {
  return encode(version, out, [&](Stream* s) { return put_command(s, message, joints); });
}

}  // namespace palpa::fri
