// TCP, UDP and serial transports on loopback / a pty: bytes both ways, the tap, source filtering.
#include <gtest/gtest.h>

#include <pty.h>
#include <unistd.h>

#include <functional>

#include "drivers/transport/serial_transport.hpp"
#include "drivers/transport/tcp_transport.hpp"
#include "drivers/transport/udp_transport.hpp"

namespace palpa::transport {
namespace {

using namespace std::chrono_literals;
using ByteVec = std::vector<std::uint8_t>;
namespace ip = asio::ip;

struct TapRecord {
  Direction direction;
  ByteVec bytes;
};

TEST(TransportTcp, ConnectsWritesReadsAndTapsBothDirections) {
  asio::io_context io;
  ip::tcp::acceptor acceptor(io, {ip::make_address("127.0.0.1"), 0});
  ip::tcp::socket server(io);
  std::array<std::uint8_t, 16> server_buf{};
  acceptor.async_accept(server, [&](error_code ec) {
    ASSERT_FALSE(ec);
    server.async_read_some(asio::buffer(server_buf), [&](error_code ec2, std::size_t n) {
      ASSERT_FALSE(ec2);
      // Echo reversed, so the test sees the server's bytes, not its own.
      ByteVec back(server_buf.begin(), server_buf.begin() + static_cast<std::ptrdiff_t>(n));
      std::reverse(back.begin(), back.end());
      asio::write(server, asio::buffer(back));
    });
  });

  auto t =
      TcpTransport::create(io, TcpOptions{"127.0.0.1", acceptor.local_endpoint().port(), true});
  std::vector<TapRecord> taps;
  t->set_tap([&](Direction d, std::span<const std::uint8_t> b, Clock::time_point) {
    taps.push_back({d, ByteVec(b.begin(), b.end())});
  });
  const ByteVec out = {1, 2, 3};
  ByteVec in;
  std::array<std::uint8_t, 16> buf{};
  t->async_connect([&](error_code ec) {
    ASSERT_FALSE(ec) << ec.message();
    t->async_write(out, [&](error_code ec2, std::size_t n) {
      ASSERT_FALSE(ec2);
      EXPECT_EQ(n, 3U);
    });
    t->async_read_some(buf, [&](error_code ec3, std::size_t n) {
      ASSERT_FALSE(ec3);
      in.assign(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
    });
  });
  io.run_for(2s);
  EXPECT_EQ(in, (ByteVec{3, 2, 1}));
  ASSERT_EQ(taps.size(), 2U);
  EXPECT_EQ(taps[0].direction, Direction::kSent);
  EXPECT_EQ(taps[0].bytes, out);
  EXPECT_EQ(taps[1].direction, Direction::kReceived);
  EXPECT_EQ(taps[1].bytes, in);
  EXPECT_EQ(t->describe(), "tcp 127.0.0.1:" + std::to_string(acceptor.local_endpoint().port()));
}

TEST(TransportTcp, RefusedConnectAndCloseAreReported) {
  asio::io_context io;
  std::uint16_t port = 0;
  {
    ip::tcp::acceptor probe(io, {ip::make_address("127.0.0.1"), 0});
    port = probe.local_endpoint().port();
  }
  auto t = TcpTransport::create(io, TcpOptions{"127.0.0.1", port, true});
  std::optional<error_code> result;
  t->async_connect([&](error_code ec) { result = ec; });
  io.run_for(2s);
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(*result, asio::error::connection_refused);
}

TEST(TransportTcp, PendingReadEndsWithOperationAbortedOnClose) {
  asio::io_context io;
  ip::tcp::acceptor acceptor(io, {ip::make_address("127.0.0.1"), 0});
  ip::tcp::socket server(io);
  acceptor.async_accept(server, [](error_code) {});
  auto t =
      TcpTransport::create(io, TcpOptions{"127.0.0.1", acceptor.local_endpoint().port(), true});
  std::array<std::uint8_t, 4> buf{};
  std::optional<error_code> read_result;
  t->async_connect([&](error_code ec) {
    ASSERT_FALSE(ec);
    t->async_read_some(buf, [&](error_code ec2, std::size_t) { read_result = ec2; });
    asio::post(io, [&] { t->close(); });
  });
  io.run_for(2s);
  ASSERT_TRUE(read_result.has_value());
  EXPECT_EQ(*read_result, asio::error::operation_aborted);
  EXPECT_FALSE(t->is_open());
}

TEST(TransportUdp, ServesADatagramInPiecesAndDropsOtherSources) {
  asio::io_context io;
  ip::udp::socket device(io, {ip::make_address("127.0.0.1"), 0});
  ip::udp::socket stranger(io, {ip::make_address("127.0.0.2"), 0});
  auto t = UdpTransport::create(
      io, UdpOptions{"127.0.0.1", device.local_endpoint().port(), "127.0.0.1", 0});
  std::optional<error_code> connected;
  t->async_connect([&](error_code ec) { connected = ec; });
  io.run_for(100ms);
  ASSERT_TRUE(connected.has_value());
  ASSERT_FALSE(*connected) << connected->message();
  const auto host = t->local_endpoint();
  ASSERT_NE(host.port(), 0);

  // The host's datagram reaches the device whole.
  const ByteVec request = {0xAA, 0xAA, 0xAA, 0x22, 0x00, 0x00, 0x0E, 0x76};
  t->async_write(request, [](error_code ec, std::size_t) { ASSERT_FALSE(ec); });
  std::array<std::uint8_t, 64> dbuf{};
  ip::udp::endpoint from;
  std::size_t got = 0;
  device.async_receive_from(asio::buffer(dbuf), from, [&](error_code ec, std::size_t n) {
    ASSERT_FALSE(ec);
    got = n;
  });
  io.restart();
  io.run_for(200ms);
  ASSERT_EQ(got, request.size());
  EXPECT_TRUE(std::equal(request.begin(), request.end(), dbuf.begin()));

  // A stranger's datagram is dropped, the device's is served 3 bytes at a time.
  stranger.send_to(asio::buffer(ByteVec{9, 9, 9}), host);
  device.send_to(asio::buffer(ByteVec{1, 2, 3, 4, 5, 6, 7}), host);
  ByteVec received;
  std::array<std::uint8_t, 3> small{};
  std::function<void()> read = [&] {
    t->async_read_some(small, [&](error_code ec, std::size_t n) {
      ASSERT_FALSE(ec);
      received.insert(received.end(), small.begin(),
                      small.begin() + static_cast<std::ptrdiff_t>(n));
      if (received.size() < 7) {
        read();
      }
    });
  };
  read();
  io.restart();
  io.run_for(300ms);
  EXPECT_EQ(received, (ByteVec{1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(t->dropped_datagrams(), 1U);
}

TEST(TransportSerial, CarriesBytesThroughAPty) {
  int master = -1;
  int slave = -1;
  char name[128] = {};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  asio::io_context io;
  auto t = SerialTransport::create(io, SerialOptions{name, 115200, 2, false});
  std::optional<error_code> connected;
  t->async_connect([&](error_code ec) { connected = ec; });
  io.run_for(100ms);
  io.restart();
  ASSERT_TRUE(connected.has_value());
  ASSERT_FALSE(*connected) << t->report().note;
  EXPECT_EQ(t->describe(), std::string("serial ") + name + " 115200 8N2");

  const ByteVec out = {0xAA, 0xAA, 0xAA, 0x07, 0x00, 0x00, 0x35, 0x4C};
  t->async_write(out, [](error_code ec, std::size_t) { ASSERT_FALSE(ec); });
  io.run_for(100ms);
  io.restart();
  ByteVec at_master(out.size());
  std::size_t have = 0;
  while (have < out.size()) {
    const ssize_t n = ::read(master, at_master.data() + have, out.size() - have);
    ASSERT_GT(n, 0);
    have += static_cast<std::size_t>(n);
  }
  EXPECT_EQ(at_master, out);

  const ByteVec in = {0xAA, 0xAA, 0xAA, 0x07, 0x02, 0x00};
  ASSERT_EQ(::write(master, in.data(), in.size()), static_cast<ssize_t>(in.size()));
  ByteVec got;
  std::array<std::uint8_t, 16> buf{};
  std::function<void()> read = [&] {
    t->async_read_some(buf, [&](error_code ec, std::size_t n) {
      ASSERT_FALSE(ec);
      got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
      if (got.size() < in.size()) {
        read();
      }
    });
  };
  read();
  io.run_for(300ms);
  EXPECT_EQ(got, in);
  t->close();
  ::close(master);
  ::close(slave);
}

TEST(TransportSerial, MissingDeviceFailsWithTheReason) {
  asio::io_context io;
  auto t = SerialTransport::create(io, SerialOptions{"/dev/palpa-no-such-tty", 115200, 2, false});
  std::optional<error_code> connected;
  t->async_connect([&](error_code ec) { connected = ec; });
  io.run();
  ASSERT_TRUE(connected.has_value());
  EXPECT_TRUE(*connected);
  EXPECT_NE(t->report().note.find("/dev/palpa-no-such-tty"), std::string::npos) << t->report().note;
}

}  // namespace
}  // namespace palpa::transport
