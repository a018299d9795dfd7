// Byte-exact tests against every example frame of protocols.md §1.2.2, in both directions.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "drivers/wsg50/crc.hpp"
#include "drivers/wsg50/frame.hpp"
#include "drivers/wsg50/messages.hpp"

namespace palpa::wsg50 {
namespace {

using Bytes8 = std::vector<std::uint8_t>;

struct RequestExample {
  const char* name;
  Request request;
  Bytes8 frame;
};

std::vector<RequestExample> request_examples() {
  return {
      {"loop",
       req::Loop{{1, 2, 3, 4}},
       {0xAA, 0xAA, 0xAA, 0x06, 0x04, 0x00, 0x01, 0x02, 0x03, 0x04, 0x4B, 0x66}},
      {"disconnect", req::Disconnect{}, {0xAA, 0xAA, 0xAA, 0x07, 0x00, 0x00, 0x35, 0x4C}},
      {"homing",
       req::Homing{req::HomingDirection::kDefault},
       {0xAA, 0xAA, 0xAA, 0x20, 0x01, 0x00, 0x00, 0x8F, 0x83}},
      {"move",
       req::Move{false, false, 50.0F, 20.0F},
       {0xAA, 0xAA, 0xAA, 0x21, 0x09, 0x00, 0x00, 0x00, 0x00, 0x48, 0x42, 0x00, 0x00, 0xA0, 0x41,
        0xED, 0x28}},
      {"stop", req::Stop{}, {0xAA, 0xAA, 0xAA, 0x22, 0x00, 0x00, 0x0E, 0x76}},
      {"fast stop", req::FastStop{}, {0xAA, 0xAA, 0xAA, 0x23, 0x00, 0x00, 0xAC, 0x1C}},
      {"ack",
       req::AckFastStop{},
       {0xAA, 0xAA, 0xAA, 0x24, 0x03, 0x00, 0x61, 0x63, 0x6B, 0xDC, 0xB9}},
      {"grasp",
       req::Grasp{20.0F, 30.0F},
       {0xAA, 0xAA, 0xAA, 0x25, 0x08, 0x00, 0x00, 0x00, 0xA0, 0x41, 0x00, 0x00, 0xF0, 0x41, 0xF1,
        0xD5}},
      {"release",
       req::Release{50.0F, 30.0F},
       {0xAA, 0xAA, 0xAA, 0x26, 0x08, 0x00, 0x00, 0x00, 0x48, 0x42, 0x00, 0x00, 0xF0, 0x41, 0x51,
        0xE5}},
      {"set acceleration",
       req::SetAcceleration{500.0F},
       {0xAA, 0xAA, 0xAA, 0x30, 0x04, 0x00, 0x00, 0x00, 0xFA, 0x43, 0x4A, 0x58}},
      {"get acceleration",
       req::GetAcceleration{},
       {0xAA, 0xAA, 0xAA, 0x31, 0x00, 0x00, 0x68, 0xA5}},
      {"set force limit",
       req::SetForceLimit{40.0F},
       {0xAA, 0xAA, 0xAA, 0x32, 0x04, 0x00, 0x00, 0x00, 0x20, 0x42, 0x87, 0x02}},
      {"get force limit", req::GetForceLimit{}, {0xAA, 0xAA, 0xAA, 0x33, 0x00, 0x00, 0x2C, 0x70}},
      // The limits palpad sets and reads back on every connect (§1.7, 0x32–0x36).
      {"set force limit 20",
       req::SetForceLimit{20.0F},
       {0xAA, 0xAA, 0xAA, 0x32, 0x04, 0x00, 0x00, 0x00, 0xA0, 0x41, 0xF5, 0x22}},
      {"set soft limits 2 / 108 mm",
       req::SetSoftLimits{2.0F, 108.0F},
       {0xAA, 0xAA, 0xAA, 0x34, 0x08, 0x00, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0xD8, 0x42, 0xE1,
        0xD3}},
      {"get soft limits", req::GetSoftLimits{}, {0xAA, 0xAA, 0xAA, 0x35, 0x00, 0x00, 0xF1, 0x2C}},
      {"clear soft limits",
       req::ClearSoftLimits{},
       {0xAA, 0xAA, 0xAA, 0x36, 0x00, 0x00, 0x17, 0x93}},
      {"tare", req::Tare{}, {0xAA, 0xAA, 0xAA, 0x38, 0x00, 0x00, 0xEA, 0xCF}},
      {"system state",
       req::GetSystemState{},
       {0xAA, 0xAA, 0xAA, 0x40, 0x03, 0x00, 0x00, 0x00, 0x00, 0xF5, 0x70}},
      {"grasping state",
       req::GetGraspingState{},
       {0xAA, 0xAA, 0xAA, 0x41, 0x03, 0x00, 0x00, 0x00, 0x00, 0xDE, 0x42}},
      {"opening width",
       req::GetOpeningWidth{},
       {0xAA, 0xAA, 0xAA, 0x43, 0x03, 0x00, 0x00, 0x00, 0x00, 0xB8, 0x10}},
      {"opening width auto 10 ms",
       req::GetOpeningWidth{AutoUpdate{true, false, 10}},
       {0xAA, 0xAA, 0xAA, 0x43, 0x03, 0x00, 0x01, 0x0A, 0x00, 0x35, 0x93}},
      {"speed",
       req::GetSpeed{},
       {0xAA, 0xAA, 0xAA, 0x44, 0x03, 0x00, 0x00, 0x00, 0x00, 0x3C, 0xD1}},
      {"force",
       req::GetForce{},
       {0xAA, 0xAA, 0xAA, 0x45, 0x03, 0x00, 0x00, 0x00, 0x00, 0x17, 0xE3}},
      {"temperature", req::GetTemperature{}, {0xAA, 0xAA, 0xAA, 0x46, 0x00, 0x00, 0x86, 0xB7}},
      {"system information",
       req::GetSystemInfo{},
       {0xAA, 0xAA, 0xAA, 0x50, 0x00, 0x00, 0xDB, 0x87}},
      {"script read",
       req::ScriptRead{},
       {0xAA, 0xAA, 0xAA, 0xB0, 0x09, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0xE5, 0x50}},
      {"script velocity -10",
       req::ScriptVelocity{0, 0.0F, -10.0F},
       {0xAA, 0xAA, 0xAA, 0xB2, 0x09, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x20, 0xC1,
        0x48, 0xD7}},
  };
}

struct ResponseExample {
  const char* name;
  Response response;
  Bytes8 frame;
};

std::vector<ResponseExample> response_examples() {
  return {
      {"homing pending",
       Response{CommandId::kHoming, StatusCode::kCmdPending, {}},
       {0xAA, 0xAA, 0xAA, 0x20, 0x02, 0x00, 0x1A, 0x00, 0xFC, 0x32}},
      {"homing success",
       Response{CommandId::kHoming, StatusCode::kSuccess, {}},
       {0xAA, 0xAA, 0xAA, 0x20, 0x02, 0x00, 0x00, 0x00, 0xB3, 0xFD}},
      {"opening width 50",
       Response{CommandId::kGetOpeningWidth, StatusCode::kSuccess, 50.0F},
       {0xAA, 0xAA, 0xAA, 0x43, 0x06, 0x00, 0x00, 0x00, 0x00, 0x00, 0x48, 0x42, 0x62, 0xFF}},
      {"system state referenced",
       Response{CommandId::kGetSystemState, StatusCode::kSuccess, SystemState{0x00000001}},
       {0xAA, 0xAA, 0xAA, 0x40, 0x06, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x65, 0xBD}},
      {"grasping holding",
       Response{CommandId::kGetGraspingState, StatusCode::kSuccess, GraspingState::kHolding},
       {0xAA, 0xAA, 0xAA, 0x41, 0x03, 0x00, 0x00, 0x00, 0x04, 0x5A, 0x02}},
      {"script unknown",
       Response{CommandId::kScriptRead, StatusCode::kCmdUnknown, {}},
       {0xAA, 0xAA, 0xAA, 0xB0, 0x02, 0x00, 0x0E, 0x00, 0xA9, 0x58}},
      {"set force limit done",
       Response{CommandId::kSetForceLimit, StatusCode::kSuccess, {}},
       {0xAA, 0xAA, 0xAA, 0x32, 0x02, 0x00, 0x00, 0x00, 0x9C, 0x93}},
      {"force limit 20",
       Response{CommandId::kGetForceLimit, StatusCode::kSuccess, 20.0F},
       {0xAA, 0xAA, 0xAA, 0x33, 0x06, 0x00, 0x00, 0x00, 0x00, 0x00, 0xA0, 0x41, 0x8F, 0x8F}},
      {"soft limits 2 / 108 mm",
       Response{CommandId::kGetSoftLimits, StatusCode::kSuccess, SoftLimits{2.0F, 108.0F}},
       {0xAA, 0xAA, 0xAA, 0x35, 0x0A, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0xD8,
        0x42, 0x16, 0xFF}},
      {"set soft limits out of range",
       Response{CommandId::kSetSoftLimits, StatusCode::kRangeError, {}},
       {0xAA, 0xAA, 0xAA, 0x34, 0x02, 0x00, 0x1C, 0x00, 0x27, 0xB5}},
  };
}

TEST(Wsg50Crc, MatchesTheComputedFactsOfTheSpec) {
  const std::string check = "123456789";
  EXPECT_EQ(crc16(std::span(reinterpret_cast<const std::uint8_t*>(check.data()), check.size())),
            0x6EB4);
  const Bytes8 preamble = {0xAA, 0xAA, 0xAA};
  EXPECT_EQ(crc16(preamble), kCrcAfterPreamble);
  // MBJ's literal, residue 0 over the whole frame.
  const Bytes8 frame = {0xAA, 0xAA, 0xAA, 0x40, 0x03, 0x00, 0x01, 0x08, 0x3E, 0x43, 0x4C};
  EXPECT_EQ(crc16(frame), 0);
  EXPECT_EQ(encode_frame(0x40, std::span(frame).subspan(6, 3)), frame);
}

TEST(Wsg50Codec, EncodesEveryExampleRequestByteExact) {
  for (const auto& ex : request_examples()) {
    EXPECT_EQ(encode_request(ex.request), ex.frame) << ex.name;
    EXPECT_EQ(crc16(ex.frame), 0) << ex.name;
  }
}

TEST(Wsg50Codec, DecodesEveryExampleRequest) {
  for (const auto& ex : request_examples()) {
    auto frame = decode_frame(ex.frame);
    ASSERT_TRUE(frame.ok()) << ex.name << ": " << frame.error().message();
    auto request = decode_request(*frame);
    ASSERT_TRUE(request.ok()) << ex.name << ": " << request.error().message();
    EXPECT_EQ(*request, ex.request) << ex.name;
  }
}

TEST(Wsg50Codec, EncodesEveryExampleResponseByteExact) {
  for (const auto& ex : response_examples()) {
    EXPECT_EQ(encode_response(ex.response), ex.frame) << ex.name;
  }
}

TEST(Wsg50Codec, DecodesEveryExampleResponse) {
  for (const auto& ex : response_examples()) {
    auto frame = decode_frame(ex.frame);
    ASSERT_TRUE(frame.ok()) << ex.name << ": " << frame.error().message();
    auto response = decode_response(*frame);
    ASSERT_TRUE(response.ok()) << ex.name << ": " << response.error().message();
    EXPECT_EQ(*response, ex.response) << ex.name;
  }
}

TEST(Wsg50Codec, RoundTripsEveryOtherRequest) {
  const std::vector<Request> requests = {
      req::Homing{req::HomingDirection::kNegative},
      req::Move{true, true, -5.5F, 100.0F},
      req::SetSoftLimits{2.0F, 108.0F},
      req::GetSoftLimits{},
      req::ClearSoftLimits{},
      req::OverdriveMode{true},
      req::GetGraspingStatistics{true},
      req::GetForce{AutoUpdate{true, true, 50}},
      req::SetDeviceTag{"left cell"},
      req::GetDeviceTag{},
      req::GetSystemLimits{},
      req::GetFingerInfo{1},
      req::GetFingerFlags{0},
      req::FingerPowerControl{1, true},
      req::GetFingerData{1},
      req::GetFinger2Info{0},
      req::GetFinger2Flags{0},
      req::Finger2PowerControl{0, false},
      req::GetFinger2Data{0},
      req::ScriptPosition{0, 42.0F, 15.0F},
  };
  for (const auto& r : requests) {
    const auto bytes = encode_request(r);
    EXPECT_EQ(bytes[3], static_cast<std::uint8_t>(request_id(r)));
    auto frame = decode_frame(bytes);
    ASSERT_TRUE(frame.ok());
    auto back = decode_request(*frame);
    ASSERT_TRUE(back.ok()) << back.error().message();
    EXPECT_EQ(*back, r) << command_name(request_id(r));
  }
}

TEST(Wsg50Codec, MoveFlagsFollowNaltAndTk) {
  // §1.7: bit0 relative, bit1 stop on block.
  EXPECT_EQ(request_payload(req::Move{true, false, 0, 0})[0], 0x01);
  EXPECT_EQ(request_payload(req::Move{false, true, 0, 0})[0], 0x02);
}

TEST(Wsg50Codec, RoundTripsEveryResponseLayout) {
  std::array<std::uint8_t, kTactileFrameSize> tactile{};
  for (std::size_t i = 0; i < tactile.size(); ++i) {
    tactile[i] = static_cast<std::uint8_t>(i * 5);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<std::pair<Response, std::size_t>> cases = {
      {{CommandId::kLoop, StatusCode::kSuccess, Bytes{{9, 8, 7}}}, 5},
      {{CommandId::kGetAcceleration, StatusCode::kSuccess, 500.0F}, 6},
      {{CommandId::kGetForceLimit, StatusCode::kSuccess, 40.0F}, 6},
      {{CommandId::kGetSoftLimits, StatusCode::kSuccess, SoftLimits{1.0F, 109.0F}}, 10},
      {{CommandId::kGetGraspingStatistics, StatusCode::kSuccess, GraspingStatistics{70000, 3, 2}},
       10},
      {{CommandId::kGetSpeed, StatusCode::kSuccess, -12.5F}, 6},
      {{CommandId::kGetForce, StatusCode::kSuccess, 33.0F}, 6},
      {{CommandId::kGetTemperature, StatusCode::kSuccess, Temperature{-125}}, 4},
      {{CommandId::kGetSystemInfo, StatusCode::kSuccess, SystemInfo{1, 2, 0x0403, 123456}}, 10},
      {{CommandId::kGetDeviceTag, StatusCode::kSuccess, DeviceTag{"cell"}}, 6},
      {{CommandId::kGetSystemLimits, StatusCode::kSuccess,
        SystemLimits{110, 5, 420, 100, 5000, 5, 80, 160}},
       34},
      {{CommandId::kGetFingerData, StatusCode::kSuccess, Bytes{{1, 2}}}, 4},
      {{CommandId::kScriptRead, StatusCode::kSuccess,
        ScriptMeasurement{0x03, 50.0F, 1.5F, 12.0F, {nan, nan}}},
       23},
      {{CommandId::kScriptRead, StatusCode::kSuccess, ScriptTactile{std::nullopt, tactile}}, 52},
      {{CommandId::kScriptVelocity, StatusCode::kSuccess, ScriptTactile{-10.0F, tactile}}, 56},
      {{CommandId::kScriptVelocity, StatusCode::kSuccess, ScriptKinematics{20.0F, 3.0F}}, 10},
      {{CommandId::kScriptVelocity, StatusCode::kSuccess, ScriptKinematics{20.0F, std::nullopt}},
       6},
      {{CommandId::kMove, StatusCode::kAxisBlocked, {}}, 2},
      {{CommandId::kGrasp, StatusCode::kCmdFailed, {}}, 2},
  };
  for (const auto& [r, payload_size] : cases) {
    const auto bytes = encode_response(r);
    ASSERT_EQ(bytes.size(), payload_size + kFrameOverhead) << command_name(r.id);
    auto frame = decode_frame(bytes);
    ASSERT_TRUE(frame.ok());
    auto back = decode_response(*frame);
    ASSERT_TRUE(back.ok()) << back.error().message();
    EXPECT_EQ(*back, r) << command_name(r.id);
  }
}

TEST(Wsg50Codec, ReadsTkTemperatureAsInt32) {
  const Bytes8 payload = {0x00, 0x00, 0xF4, 0x01, 0x00, 0x00};  // 500 = 50.0 °C
  auto r = decode_response(Frame{0x46, payload});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(std::get<Temperature>(r->data).tenths_celsius, 500);
}

TEST(Wsg50Codec, TactileScriptResponseKeepsBytesInOrder) {
  Bytes8 payload = {0x00, 0x00};
  for (int i = 0; i < 50; ++i) {
    payload.push_back(static_cast<std::uint8_t>(200 - i));
  }
  auto r = decode_response(Frame{0xB0, payload});
  ASSERT_TRUE(r.ok());
  const auto& t = std::get<ScriptTactile>(r->data);
  EXPECT_FALSE(t.speed_mm_s.has_value());
  EXPECT_EQ(t.tactile[0], 200);
  EXPECT_EQ(t.tactile[49], 151);
}

TEST(Wsg50Codec, RejectsNonsensicalResponses) {
  // Opening width with a 3-byte value.
  auto wrong = decode_response(Frame{0x43, {0x00, 0x00, 0x00, 0x00, 0x48}});
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().code, CodecErrc::kWrongLength);
  // No status at all.
  auto short_one = decode_response(Frame{0x20, {0x00}});
  ASSERT_FALSE(short_one.ok());
  EXPECT_EQ(short_one.error().code, CodecErrc::kTooShort);
  // Success with data on a status-only command.
  auto extra = decode_response(Frame{0x22, {0x00, 0x00, 0x01}});
  ASSERT_FALSE(extra.ok());
  EXPECT_EQ(extra.error().code, CodecErrc::kWrongLength);
  // A script response of a length no script produces.
  auto script = decode_response(Frame{0xB0, Bytes8(2 + 17, 0)});
  ASSERT_FALSE(script.ok());
  EXPECT_EQ(script.error().code, CodecErrc::kWrongLength);
  // An id §1.7 does not list.
  auto unknown = decode_response(Frame{0x99, {0x00, 0x00}});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code, CodecErrc::kUnknownCommand);
}

TEST(Wsg50Codec, ErrorResponsesAreStatusOnlyAndKeepUnknownCodes) {
  auto r = decode_response(Frame{0x43, {0x2A, 0x00}});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(static_cast<std::uint16_t>(r->status), 42);
  EXPECT_EQ(status_name(r->status), "status 42");
  EXPECT_TRUE(std::holds_alternative<std::monostate>(r->data));
}

TEST(Wsg50Codec, RequestDecodeErrorsCarryTheGrippersAnswer) {
  auto unknown = decode_request(Frame{0x99, {}});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().status(), StatusCode::kCmdUnknown);
  auto format = decode_request(Frame{0x21, {0x00, 0x01}});
  ASSERT_FALSE(format.ok());
  EXPECT_EQ(format.error().status(), StatusCode::kCmdFormatError);
  auto key = decode_request(Frame{0x24, {'a', 'c', 'x'}});
  ASSERT_FALSE(key.ok());
  EXPECT_EQ(key.error().code, CodecErrc::kBadValue);
  EXPECT_EQ(key.error().status(), StatusCode::kCmdFormatError);
  auto params = decode_request(Frame{0x07, {0x01}});
  ASSERT_FALSE(params.ok());
  EXPECT_EQ(params.error().code, CodecErrc::kWrongLength);
}

TEST(Wsg50Status, NamesCodesFlagsAndStates) {
  EXPECT_EQ(status_name(StatusCode::kCmdPending), "E_CMD_PENDING");
  EXPECT_EQ(status_name(StatusCode::kFileExists), "E_FILE_EXISTS");
  EXPECT_EQ(static_cast<int>(StatusCode::kAxisBlocked), 29);
  SystemState s{0x00001003};
  EXPECT_TRUE(s.referenced());
  EXPECT_TRUE(s.moving());
  EXPECT_TRUE(s.fast_stop());
  EXPECT_FALSE(s.has(StateFlag::kScriptRunning));
  EXPECT_EQ(describe(s), "SF_REFERENCED|SF_MOVING|SF_FAST_STOP");
  EXPECT_EQ(describe(SystemState{1U << 10}), "bit10");
  s.set(StateFlag::kFastStop, false);
  EXPECT_EQ(s.bits, 0x3U);
  EXPECT_EQ(grasping_state_name(GraspingState::kNoPartFound), "NO_PART_FOUND");
  EXPECT_EQ(grasping_state_name(static_cast<GraspingState>(9)), "reserved 9");
  EXPECT_EQ(command_name(CommandId::kGrasp), "grasp (0x25)");
  EXPECT_TRUE(allows_pending(CommandId::kTare));
  EXPECT_FALSE(allows_pending(CommandId::kGetOpeningWidth));
  EXPECT_TRUE(supports_auto_update(CommandId::kGetForce));
  EXPECT_FALSE(supports_auto_update(CommandId::kGetTemperature));
}

}  // namespace
}  // namespace palpa::wsg50
