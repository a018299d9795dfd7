// The WSG 50 byte stream over CAN (protocols.md §1.10): framing without a socket, and the SocketCAN
// transport where the kernel has PF_CAN and a vcan interface.
#include <gtest/gtest.h>

#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "drivers/transport/can_framing.hpp"
#include "drivers/transport/can_transport.hpp"
#include "drivers/wsg50/frame.hpp"
#include "palpa/errno_text.hpp"

namespace palpa::transport {
namespace {

using ByteVec = std::vector<std::uint8_t>;

TEST(TransportCanFraming, HomingIsOneFullFrameAndOneByte) {
  // §1.10's example: frame 1 = AA AA AA 20 01 00 00 <crcLo>, frame 2 (DLC 1) = <crcHi>.
  const ByteVec homing = {0xAA, 0xAA, 0xAA, 0x20, 0x01, 0x00, 0x00, 0x8F, 0x83};
  const auto frames = split_into_can_frames(homing, CanIds{});
  ASSERT_EQ(frames.size(), 2U);
  EXPECT_EQ(frames[0].id, 0x001U);
  EXPECT_FALSE(frames[0].extended);
  EXPECT_EQ(frames[0].dlc, 8);
  EXPECT_EQ(ByteVec(frames[0].bytes().begin(), frames[0].bytes().end()),
            (ByteVec{0xAA, 0xAA, 0xAA, 0x20, 0x01, 0x00, 0x00, 0x8F}));
  EXPECT_EQ(frames[1].dlc, 1);
  EXPECT_EQ(frames[1].data[0], 0x83);
}

TEST(TransportCanFraming, SplitsAndJoinsAnyLengthInOrder) {
  CanIds ids{0x123, 0x456, false};
  for (std::size_t n : {0U, 1U, 7U, 8U, 9U, 16U, 17U, 100U}) {
    ByteVec bytes(n);
    for (std::size_t i = 0; i < n; ++i) {
      bytes[i] = static_cast<std::uint8_t>(i * 7 + 1);
    }
    const auto frames = split_into_can_frames(bytes, ids);
    EXPECT_EQ(frames.size(), (n + 7) / 8) << n;
    ByteVec joined;
    for (auto f : frames) {
      EXPECT_EQ(f.id, 0x123U);
      f.id = 0x456;  // as the gripper would answer
      const auto part = stream_bytes(f, ids);
      joined.insert(joined.end(), part.begin(), part.end());
    }
    EXPECT_EQ(joined, bytes) << n;
  }
}

TEST(TransportCanFraming, ReceivesOnlyTheConfiguredId) {
  CanFrame f;
  f.id = 0x002;
  f.dlc = 2;
  f.data = {1, 2};
  EXPECT_EQ(stream_bytes(f, CanIds{0x001, 0x003, false}).size(), 0U);
  EXPECT_EQ(stream_bytes(f, CanIds{0x001, 0x002, false}).size(), 2U);
  EXPECT_EQ(stream_bytes(f, CanIds{0x001, std::nullopt, false}).size(), 2U);  // NALT checks no id
}

TEST(TransportCanFraming, LinuxFrameLayoutRoundTrips) {
  CanFrame f;
  f.id = 0x1ABCDE;
  f.extended = true;
  f.dlc = 3;
  f.data = {0xAA, 0xBB, 0xCC};
  const auto raw = to_linux_frame(f);
  struct can_frame k {};
  std::memcpy(&k, raw.data(), sizeof k);
  EXPECT_EQ(k.can_id, 0x1ABCDEU | CAN_EFF_FLAG);
  EXPECT_EQ(k.can_dlc, 3);
  EXPECT_EQ(k.data[2], 0xCC);
  auto back = from_linux_frame(raw);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, f);

  CanFrame s;
  s.id = 0x7FF;
  s.dlc = 8;
  auto std_raw = to_linux_frame(s);
  std::memcpy(&k, std_raw.data(), sizeof k);
  EXPECT_EQ(k.can_id, 0x7FFU);
}

TEST(TransportCanFraming, RejectsBadFramesAndIds) {
  struct can_frame k {};
  k.can_id = 0x001;
  k.can_dlc = 9;
  std::array<std::uint8_t, kLinuxCanFrameSize> raw{};
  std::memcpy(raw.data(), &k, sizeof k);
  EXPECT_FALSE(from_linux_frame(raw).ok());
  k.can_dlc = 1;
  k.can_id = 0x001 | CAN_RTR_FLAG;
  std::memcpy(raw.data(), &k, sizeof k);
  EXPECT_FALSE(from_linux_frame(raw).ok());
  EXPECT_FALSE(validate(CanIds{0x800, std::nullopt, false}).ok());
  EXPECT_TRUE(validate(CanIds{0x800, std::nullopt, true}).ok());
  EXPECT_FALSE(validate(CanIds{0x001, 0x20000000U, true}).ok());
}

// SocketCAN needs PF_CAN in the kernel and a (virtual) CAN interface named vcan0.
TEST(TransportCanSocket, CarriesAWsgFrameOverVcan) {
  const int probe = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (probe < 0) {
    GTEST_SKIP()
        << "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: " << palpa::errno_text(errno)
        << " — this kernel has no SocketCAN; the CAN framing is covered by TransportCanFraming";
  }
  ::close(probe);
  asio::io_context io;
  CanOptions host{"vcan0", CanIds{0x001, 0x002, false}};
  CanOptions gripper{"vcan0", CanIds{0x002, 0x001, false}};
  auto a = CanTransport::create(io, host);
  auto b = CanTransport::create(io, gripper);
  error_code ea, eb;
  a->async_connect([&](error_code ec) { ea = ec; });
  b->async_connect([&](error_code ec) { eb = ec; });
  io.run();
  io.restart();
  if (ea || eb) {
    GTEST_SKIP() << "no usable vcan0 interface: " << a->last_error() << " / " << b->last_error();
  }
  const auto frame = wsg50::encode_frame(0x06, ByteVec{1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  ByteVec got;
  std::array<std::uint8_t, 64> buf{};
  std::function<void()> read = [&] {
    b->async_read_some(buf, [&](error_code ec, std::size_t n) {
      ASSERT_FALSE(ec) << ec.message();
      got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
      if (got.size() < frame.size()) {
        read();
      }
    });
  };
  read();
  a->async_write(frame, [&](error_code ec, std::size_t n) {
    EXPECT_FALSE(ec);
    EXPECT_EQ(n, frame.size());
  });
  io.run_for(std::chrono::seconds(2));
  EXPECT_EQ(got, frame);
}

TEST(TransportCanSocket, ConnectReportsAMissingKernelFeatureOrInterface) {
  asio::io_context io;
  auto t = CanTransport::create(io, CanOptions{"palpa-no-such-can", CanIds{}});
  std::optional<error_code> result;
  t->async_connect([&](error_code ec) { result = ec; });
  io.run();
  ASSERT_TRUE(result.has_value());
  EXPECT_TRUE(*result);  // either no PF_CAN or no such interface: never a silent success
  EXPECT_FALSE(t->last_error().empty());
  EXPECT_FALSE(t->is_open());
}

}  // namespace
}  // namespace palpa::transport
