// FRI codec: exact bytes of protocols.md §3.8, both array encodings decoded, every malformed case
// rejected with its reason.
#include "drivers/fri/codec.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "pb_writer.hpp"

namespace palpa::fri {
namespace {

using test::PbWriter;
using Bytes = std::vector<std::uint8_t>;

Bytes encode(const CommandMessage& m, Version v = Version::k1) {
  std::array<std::uint8_t, kMaxDatagramSize> buffer{};
  auto n = encode_command(m, v, buffer);
  EXPECT_TRUE(n.ok());
  return n.ok() ? Bytes(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(*n)) : Bytes{};
}

const JointArray kExampleJoints{0.0, 0.1, 0.2, 0.30000000000000004, 0.4, 0.5, 0.6000000000000001};

// §3.8: command, seq 5, reflected 1234, jointPosition [0, 0.1, …, 0.6] (78 bytes).
const Bytes kExampleCommand{0x0A, 0x09, 0x08, 0x81, 0x80, 0x0D, 0x10, 0x05, 0x18, 0xD2, 0x09,  //
                            0x12, 0x41, 0x0A, 0x3F,                                            //
                            0x09, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,              //
                            0x09, 0x9A, 0x99, 0x99, 0x99, 0x99, 0x99, 0xB9, 0x3F,              //
                            0x09, 0x9A, 0x99, 0x99, 0x99, 0x99, 0x99, 0xC9, 0x3F,              //
                            0x09, 0x34, 0x33, 0x33, 0x33, 0x33, 0x33, 0xD3, 0x3F,              //
                            0x09, 0x9A, 0x99, 0x99, 0x99, 0x99, 0x99, 0xD9, 0x3F,              //
                            0x09, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xE0, 0x3F,              //
                            0x09, 0x34, 0x33, 0x33, 0x33, 0x33, 0x33, 0xE3, 0x3F};

TEST(FriCodec, EncodesTheSdkCommandExampleExactly) {
  CommandMessage m;
  m.header = {kCommandMessageId, 5, 1234};
  m.joint_position = kExampleJoints;
  EXPECT_EQ(encode(m), kExampleCommand);
}

TEST(FriCodec, WrenchIsAppendedPackedInsideCommandData) {
  CommandMessage m;
  m.header = {kCommandMessageId, 5, 1234};
  m.joint_position = kExampleJoints;
  m.wrench = CartesianArray{1, 2, 3, 0, 0, 0};
  const Bytes bytes = encode(m);
  ASSERT_EQ(bytes.size(), 130U);
  EXPECT_EQ(bytes[12], 0x75);  // commandData length
  Bytes expected = kExampleCommand;
  expected[12] = 0x75;
  for (std::uint8_t b : Bytes{0x12, 0x32, 0x0A, 0x30}) {
    expected.push_back(b);
  }
  PbWriter doubles;
  for (double d : {1.0, 2.0, 3.0, 0.0, 0.0, 0.0}) {
    doubles.fixed64(d);
  }
  expected.insert(expected.end(), doubles.bytes.begin(), doubles.bytes.end());
  EXPECT_EQ(bytes, expected);
}

TEST(FriCodec, HeaderOnlyCommandRawAndIn27Framing) {
  CommandMessage m;
  m.header = {kCommandMessageId, 0, 0};
  const Bytes raw{0x0A, 0x08, 0x08, 0x81, 0x80, 0x0D, 0x10, 0x00, 0x18, 0x00};
  EXPECT_EQ(encode(m, Version::k1), raw);
  EXPECT_EQ(encode(m, Version::k2_5), raw);
  Bytes framed{0x0A, 0x00, 0x00, 0x00};
  framed.insert(framed.end(), raw.begin(), raw.end());
  for (std::uint8_t b : Bytes{0xFB, 0xBF, 0xD6, 0x86}) {
    framed.push_back(b);
  }
  EXPECT_EQ(encode(m, Version::k2_7), framed);

  CommandMessage back;
  ASSERT_TRUE(decode_command(framed, Version::k2_7, back).ok());
  EXPECT_EQ(back.header.message_id, kCommandMessageId);
  EXPECT_FALSE(back.joint_position.has_value());
}

TEST(FriCodec, Crc32CheckValue) {
  const std::string text = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}), 0xCBF43926U);
}

TEST(FriCodec, EncoderRespectsTheBufferSize) {
  CommandMessage m;
  m.header = {kCommandMessageId, 5, 1234};
  m.joint_position = kExampleJoints;
  std::array<std::uint8_t, 77> small{};
  auto n = encode_command(m, Version::k1, small);
  ASSERT_FALSE(n.ok());
  EXPECT_EQ(n.error(), EncodeError::kBufferTooSmall);
}

// A monitoring message built byte by byte: robotInfo, monitorData with 7-value JointValues,
// connection info {2, 3, 5, 1}, ipoData {jointPosition, clientCommandMode 1, overlayType 1,
// trackingPerformance 1}.
PbWriter monitoring(bool packed, std::uint32_t id = kMonitoringMessageId) {
  const std::initializer_list<double> q{0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7};
  const std::initializer_list<double> ipo{0.11, -0.21, 0.31, -0.41, 0.51, -0.61, 0.71};
  PbWriter robot;
  robot.uint_field(1, 7).uint_field(2, 0);
  for (int i = 0; i < 7; ++i) {
    robot.uint_field(5, 2);
  }
  robot.uint_field(6, 2).uint_field(7, 0);
  PbWriter ts;
  ts.uint_field(1, 1700000000).uint_field(2, 250000000);
  PbWriter data;
  data.message(1, test::joint_values(q, packed))
      .message(2, test::joint_values({1, 2, 3, 4, 5, 6, 7}, packed))
      .message(3, test::joint_values(ipo, packed))
      .message(5, test::joint_values({0, 0, 0, 0, 0, 0, -1.5}, packed))
      .message(15, ts);
  PbWriter conn;
  conn.uint_field(1, 2).uint_field(2, 3).uint_field(3, 5).uint_field(4, 1);
  PbWriter ipo_data;
  ipo_data.message(1, test::joint_values(ipo, packed))
      .uint_field(10, 1)
      .uint_field(11, 1)
      .double_field(12, 1.0);
  PbWriter m;
  m.message(1, test::header(id, 77, 76))
      .message(2, robot)
      .message(3, data)
      .message(4, conn)
      .message(5, ipo_data);
  return m;
}

void expect_example_monitoring(const MonitoringMessage& m) {
  EXPECT_EQ(m.header.message_id, kMonitoringMessageId);
  EXPECT_EQ(m.header.sequence, 77U);
  EXPECT_EQ(m.header.reflected_sequence, 76U);
  ASSERT_TRUE(m.robot_info.has_value());
  EXPECT_EQ(m.robot_info->joint_count, 7);
  ASSERT_TRUE(m.robot_info->drive_state.has_value());
  EXPECT_EQ((*m.robot_info->drive_state)[6], DriveState::kActive);
  EXPECT_EQ(m.robot_info->operation_mode, OperationMode::kAutomatic);
  ASSERT_TRUE(m.measured_joint_position.has_value());
  EXPECT_EQ(*m.measured_joint_position, (JointArray{0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7}));
  EXPECT_EQ(*m.measured_torque, (JointArray{1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ((*m.external_torque)[6], -1.5);
  EXPECT_FALSE(m.commanded_torque.has_value());
  ASSERT_TRUE(m.timestamp.has_value());
  EXPECT_EQ(m.timestamp->sec, 1700000000U);
  EXPECT_EQ(m.timestamp->nanosec, 250000000U);
  ASSERT_TRUE(m.connection_info.has_value());
  EXPECT_EQ(m.connection_info->session_state, SessionState::kMonitoringReady);
  EXPECT_EQ(m.connection_info->quality, Quality::kExcellent);
  EXPECT_EQ(m.connection_info->send_period_ms, 5U);
  EXPECT_EQ(m.connection_info->receive_multiplier, 1U);
  ASSERT_TRUE(m.ipo_joint_position.has_value());
  EXPECT_EQ((*m.ipo_joint_position)[0], 0.11);
  EXPECT_EQ(m.client_command_mode, ClientCommandMode::kPosition);
  EXPECT_EQ(m.overlay_type, OverlayType::kJoint);
  EXPECT_EQ(m.tracking_performance, 1.0);
}

TEST(FriCodec, DecodesMonitoringWithUnpackedArrays) {
  MonitoringMessage m;
  const PbWriter w = monitoring(false);
  ASSERT_TRUE(decode_monitoring(w.bytes, Version::k1, m).ok());
  expect_example_monitoring(m);
  ASSERT_TRUE(m.commanded_joint_position.has_value());  // 1.x field
  EXPECT_EQ((*m.commanded_joint_position)[6], 0.71);
}

TEST(FriCodec, DecodesMonitoringWithPackedArrays) {
  MonitoringMessage m;
  const PbWriter w = monitoring(true);
  ASSERT_TRUE(decode_monitoring(w.bytes, Version::k1, m).ok());
  expect_example_monitoring(m);
}

TEST(FriCodec, Schema2IgnoresThe1xCommandedJointPosition) {
  MonitoringMessage m;
  const PbWriter w = monitoring(false);
  ASSERT_TRUE(decode_monitoring(w.bytes, Version::k2_5, m).ok());
  expect_example_monitoring(m);
  EXPECT_FALSE(m.commanded_joint_position.has_value());
}

TEST(FriCodec, MonitoringRoundTripsInEveryVersionAndEncoding) {
  MonitoringMessage in;
  in.header = {kMonitoringMessageId, 9, 8};
  in.robot_info = RobotInfo{7, SafetyState::kNormal, std::array<DriveState, 7>{},
                            OperationMode::kT1, ControlMode::kPosition};
  in.robot_info->drive_state->fill(DriveState::kActive);
  in.measured_joint_position = JointArray{1, 2, 3, 4, 5, 6, 7};
  in.external_torque = JointArray{-1, -2, -3, -4, -5, -6, -7};
  in.timestamp = TimeStamp{10, 20};
  in.connection_info = ConnectionInfo{SessionState::kCommandingActive, Quality::kGood, 1U, 2U};
  in.ipo_joint_position = JointArray{7, 6, 5, 4, 3, 2, 1};
  in.client_command_mode = ClientCommandMode::kPosition;
  in.overlay_type = OverlayType::kJoint;
  in.tracking_performance = 0.5;
  for (Version v : {Version::k1, Version::k2_5, Version::k2_7}) {
    for (JointArrayEncoding e : {JointArrayEncoding::kUnpacked, JointArrayEncoding::kPacked}) {
      MonitoringMessage msg = in;
      msg.commanded_joint_position =
          v == Version::k1 ? std::optional<JointArray>(JointArray{1, 1, 1, 1, 1, 1, 1})
                           : std::nullopt;
      msg.external_force = v == Version::k2_7
                               ? std::optional<CartesianArray>(CartesianArray{1, 2, 3, 4, 5, 6})
                               : std::nullopt;
      if (uses_schema_2(v)) {
        msg.measured_cartesian_pose = QuaternionPose{100, 200, 300, 1, 0, 0, 0};
      }
      std::array<std::uint8_t, kMaxDatagramSize> buffer{};
      auto n = encode_monitoring(msg, v, e, buffer);
      ASSERT_TRUE(n.ok());
      MonitoringMessage out;
      ASSERT_TRUE(decode_monitoring({buffer.data(), *n}, v, out).ok());
      EXPECT_EQ(out.header.sequence, 9U);
      EXPECT_EQ(out.measured_joint_position, msg.measured_joint_position);
      EXPECT_EQ(out.external_torque, msg.external_torque);
      EXPECT_EQ(out.commanded_joint_position, msg.commanded_joint_position);
      EXPECT_EQ(out.external_force, msg.external_force);
      EXPECT_EQ(out.measured_cartesian_pose, msg.measured_cartesian_pose);
      EXPECT_EQ(out.ipo_joint_position, msg.ipo_joint_position);
      EXPECT_EQ(out.connection_info->session_state, SessionState::kCommandingActive);
      EXPECT_EQ(out.connection_info->receive_multiplier, 2U);
      EXPECT_EQ(out.robot_info->drive_state, msg.robot_info->drive_state);
      EXPECT_EQ(out.tracking_performance, 0.5);
    }
  }
}

TEST(FriCodec, ControllerSideDecodesCommands) {
  CommandMessage in;
  in.header = {kCommandMessageId, 3, 2};
  in.joint_position = kExampleJoints;
  in.joint_torque = JointArray{1, 2, 3, 4, 5, 6, 7};
  for (Version v : {Version::k1, Version::k2_7}) {
    CommandMessage out;
    const Bytes bytes = encode(in, v);
    ASSERT_TRUE(decode_command(bytes, v, out).ok());
    EXPECT_EQ(out.header.reflected_sequence, 2U);
    EXPECT_EQ(out.joint_position, in.joint_position);
    EXPECT_EQ(out.joint_torque, in.joint_torque);
  }
}

// --- malformed input ------------------------------------------------------------------------

DecodeError monitoring_error(const Bytes& bytes, Version v = Version::k1) {
  MonitoringMessage m;
  auto r = decode_monitoring(bytes, v, m);
  EXPECT_FALSE(r.ok());
  return r.ok() ? DecodeError::kMalformed : r.error();
}

PbWriter with_connection(const PbWriter& conn) {
  PbWriter m;
  m.message(1, test::header(kMonitoringMessageId, 1, 0)).message(4, conn);
  return m;
}

TEST(FriCodecRejects, MissingHeader) {
  PbWriter conn;
  conn.uint_field(1, 2).uint_field(2, 3);
  PbWriter m;
  m.message(4, conn);
  EXPECT_EQ(monitoring_error(m.bytes), DecodeError::kMissingRequiredField);
}

TEST(FriCodecRejects, MissingHeaderCounter) {
  PbWriter h;
  h.uint_field(1, kMonitoringMessageId).uint_field(2, 1);  // no reflectedSequenceCounter
  PbWriter m;
  m.message(1, h);
  EXPECT_EQ(monitoring_error(m.bytes), DecodeError::kMissingRequiredField);
}

TEST(FriCodecRejects, MissingSessionStateOrQuality) {
  PbWriter only_quality;
  only_quality.uint_field(2, 3);
  EXPECT_EQ(monitoring_error(with_connection(only_quality).bytes),
            DecodeError::kMissingRequiredField);
  PbWriter only_state;
  only_state.uint_field(1, 2);
  EXPECT_EQ(monitoring_error(with_connection(only_state).bytes),
            DecodeError::kMissingRequiredField);
}

TEST(FriCodecRejects, MissingTimestampNanoseconds) {
  PbWriter ts;
  ts.uint_field(1, 5);
  PbWriter data;
  data.message(15, ts);
  PbWriter m;
  m.message(1, test::header(kMonitoringMessageId, 1, 0)).message(3, data);
  EXPECT_EQ(monitoring_error(m.bytes), DecodeError::kMissingRequiredField);
}

TEST(FriCodecRejects, JointArrayAboveSeven) {
  for (bool packed : {false, true}) {
    PbWriter data;
    data.message(1, test::joint_values({1, 2, 3, 4, 5, 6, 7, 8}, packed));
    PbWriter m;
    m.message(1, test::header(kMonitoringMessageId, 1, 0)).message(3, data);
    EXPECT_EQ(monitoring_error(m.bytes), DecodeError::kArrayOverLimit) << packed;
  }
}

TEST(FriCodecRejects, JointArrayBelowSeven) {
  PbWriter ipo;
  ipo.message(1, test::joint_values({1, 2, 3}, false));
  PbWriter m;
  m.message(1, test::header(kMonitoringMessageId, 1, 0)).message(5, ipo);
  EXPECT_EQ(monitoring_error(m.bytes), DecodeError::kArrayCountWrong);
}

TEST(FriCodecRejects, TooManyTransformations) {
  PbWriter m;
  m.message(1, test::header(kMonitoringMessageId, 1, 0));
  PbWriter t;
  t.string_field(1, "tool");
  for (int i = 0; i < 6; ++i) {
    m.message(6, t);
  }
  EXPECT_EQ(monitoring_error(m.bytes), DecodeError::kArrayOverLimit);
}

TEST(FriCodecRejects, TransformationMatrixAboveTheVersionsLimit) {
  PbWriter t;
  t.string_field(1, "tool").doubles(2, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0},
                                    true);  // 12: a 1.x 3×4
  PbWriter m;
  m.message(1, test::header(kMonitoringMessageId, 1, 0)).message(6, t);
  MonitoringMessage out;
  ASSERT_TRUE(decode_monitoring(m.bytes, Version::k1, out).ok());
  EXPECT_EQ(out.requested_transformation_count, 1U);
  EXPECT_EQ(monitoring_error(m.bytes, Version::k2_5), DecodeError::kArrayOverLimit);  // 2.x: ≤ 7
  PbWriter thirteen;
  thirteen.string_field(1, "tool").doubles(2, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 9}, true);
  PbWriter m13;
  m13.message(1, test::header(kMonitoringMessageId, 1, 0)).message(6, thirteen);
  EXPECT_EQ(monitoring_error(m13.bytes), DecodeError::kArrayOverLimit);
}

TEST(FriCodecRejects, StringAbove63Characters) {
  PbWriter ok_name;
  ok_name.string_field(1, std::string(63, 'a'));
  PbWriter long_name;
  long_name.string_field(1, std::string(64, 'a'));
  PbWriter fine;
  fine.message(1, test::header(kMonitoringMessageId, 1, 0)).message(6, ok_name);
  MonitoringMessage out;
  EXPECT_TRUE(decode_monitoring(fine.bytes, Version::k1, out).ok());
  PbWriter bad;
  bad.message(1, test::header(kMonitoringMessageId, 1, 0)).message(6, long_name);
  EXPECT_EQ(monitoring_error(bad.bytes), DecodeError::kStringOverLimit);
}

TEST(FriCodecRejects, WrongMessageIdentifier) {
  EXPECT_EQ(monitoring_error(monitoring(false, kCommandMessageId).bytes),
            DecodeError::kWrongMessageIdentifier);
  EXPECT_EQ(monitoring_error(monitoring(false, 0x245143).bytes),
            DecodeError::kWrongMessageIdentifier);
  PbWriter header_only;
  header_only.message(1, test::header(kMonitoringMessageId, 1, 0));
  CommandMessage c;
  EXPECT_EQ(decode_command(header_only.bytes, Version::k1, c).error(),
            DecodeError::kWrongMessageIdentifier);
}

TEST(FriCodecRejects, EnumOutOfRange) {
  PbWriter conn;
  conn.uint_field(1, 5).uint_field(2, 3);
  EXPECT_EQ(monitoring_error(with_connection(conn).bytes), DecodeError::kEnumOutOfRange);
  PbWriter quality;
  quality.uint_field(1, 1).uint_field(2, 4);
  EXPECT_EQ(monitoring_error(with_connection(quality).bytes), DecodeError::kEnumOutOfRange);
  PbWriter negative;
  negative.uint_field(1, 1).key(2, 0).varint(~std::uint64_t{0});  // -1
  // The generated enums have no negative values, so nanopb reads them as unsigned: -1 overflows.
  EXPECT_EQ(monitoring_error(with_connection(negative).bytes), DecodeError::kMalformed);
}

TEST(FriCodecRejects, TruncatedAndGarbage) {
  Bytes bytes = monitoring(false).bytes;
  bytes.resize(bytes.size() - 3);
  EXPECT_EQ(monitoring_error(bytes), DecodeError::kMalformed);
  EXPECT_EQ(monitoring_error(Bytes{0xFF, 0xFF, 0xFF}), DecodeError::kMalformed);
  EXPECT_EQ(monitoring_error(Bytes{}), DecodeError::kMissingRequiredField);
  Bytes wrong_wire = {0x0B};  // field 1 with the unused wire type 3
  EXPECT_EQ(monitoring_error(wrong_wire), DecodeError::kMalformed);
}

TEST(FriCodecRejects, DatagramAbove1500Bytes) {
  // Padded with an unknown bytes field (skipped by the decoder) to exactly 1500 bytes, then one
  // more.
  const PbWriter m = monitoring(false);
  PbWriter unknown;
  unknown.key(14, 2).varint(kMaxDatagramSize - m.bytes.size() - 3);  // key + 2-byte length
  Bytes fits = m.bytes;
  fits.insert(fits.end(), unknown.bytes.begin(), unknown.bytes.end());
  ASSERT_EQ(fits.size(), m.bytes.size() + 3);
  fits.resize(kMaxDatagramSize, 0);
  MonitoringMessage out;
  ASSERT_TRUE(decode_monitoring(fits, Version::k1, out).ok());
  Bytes too_long = fits;
  too_long.push_back(0);
  EXPECT_EQ(monitoring_error(too_long), DecodeError::kTooLong);
}

Bytes framed(const Bytes& payload) {
  Bytes out(4);
  const auto n = static_cast<std::uint32_t>(payload.size());
  for (int i = 0; i < 4; ++i) {
    out[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(n >> (8 * i));
  }
  out.insert(out.end(), payload.begin(), payload.end());
  const std::uint32_t c = crc32(payload);
  for (int i = 0; i < 4; ++i) {
    out.push_back(static_cast<std::uint8_t>(c >> (8 * i)));
  }
  return out;
}

TEST(FriCodecRejects, Framing27LengthAndCrc) {
  const Bytes good = framed(monitoring(false).bytes);
  MonitoringMessage out;
  ASSERT_TRUE(decode_monitoring(good, Version::k2_7, out).ok());
  expect_example_monitoring(out);

  Bytes bad_crc = good;
  bad_crc.back() ^= 0x01;
  EXPECT_EQ(monitoring_error(bad_crc, Version::k2_7), DecodeError::kCrcMismatch);
  Bytes bad_payload = good;
  bad_payload[10] ^= 0x40;
  EXPECT_EQ(monitoring_error(bad_payload, Version::k2_7), DecodeError::kCrcMismatch);
  Bytes bad_length = good;
  bad_length[0] = static_cast<std::uint8_t>(bad_length[0] + 1);
  EXPECT_EQ(monitoring_error(bad_length, Version::k2_7), DecodeError::kFramingLength);
  EXPECT_EQ(monitoring_error(Bytes{0, 0, 0}, Version::k2_7), DecodeError::kFramingLength);
  Bytes huge_length = good;
  huge_length[3] = 0xFF;
  EXPECT_EQ(monitoring_error(huge_length, Version::k2_7), DecodeError::kFramingLength);
  // A raw 1.x datagram is not a 2.7 frame.
  EXPECT_EQ(monitoring_error(monitoring(false).bytes, Version::k2_7), DecodeError::kFramingLength);
}

TEST(FriCodecRejects, ShortWrenchAndCommandJointCount) {
  PbWriter wrench;
  wrench.doubles(1, {1, 2, 3}, true);
  PbWriter data;
  data.message(2, wrench);
  PbWriter m;
  m.message(1, test::header(kCommandMessageId, 1, 0)).message(2, data);
  CommandMessage out;
  EXPECT_EQ(decode_command(m.bytes, Version::k1, out).error(), DecodeError::kArrayCountWrong);
  PbWriter six;
  six.message(1, test::joint_values({1, 2, 3, 4, 5, 6}, false));
  PbWriter c;
  c.message(1, test::header(kCommandMessageId, 1, 0)).message(2, six);
  EXPECT_EQ(decode_command(c.bytes, Version::k1, out).error(), DecodeError::kArrayCountWrong);
}

}  // namespace
}  // namespace palpa::fri
