// UDP transport (protocols.md §1.1): frames carried in datagrams. The host binds a local port and
// sends to the device's port; datagrams from any other source address are dropped (NALT udp.c). A
// received datagram is buffered and served to async_read_some, so the session parses it like a
// stream.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "drivers/transport/byte_transport.hpp"

namespace palpa::transport {

struct UdpOptions {
  std::string host = "192.168.1.20";  // the device's address (numeric)
  std::uint16_t port = 1500;          // the device's UDP port (NALT example launch)
  std::string local_address = "0.0.0.0";
  std::uint16_t local_port = 1501;  // NALT default; 0 lets the OS choose
};

class UdpTransport final : public ByteTransport {
 public:
  static std::shared_ptr<UdpTransport> create(asio::io_context& io, UdpOptions options);

  void close() override;
  bool is_open() const override { return socket_.is_open(); }
  // The datagram's part not read yet, and what waits in the socket.
  std::size_t bytes_waiting() noexcept override;
  std::string describe() const override;
  // The bound local endpoint (after connect), e.g. to learn an OS-chosen port.
  asio::ip::udp::endpoint local_endpoint() const;
  std::uint64_t dropped_datagrams() const noexcept { return dropped_; }

  UdpTransport(asio::io_context& io, UdpOptions options);  // for make_shared; use create()

 protected:
  void do_connect(ConnectHandler handler) override;
  void do_read_some(std::span<std::uint8_t> buffer, IoHandler handler) override;
  void do_write(std::span<const std::uint8_t> bytes, IoHandler handler) override;

 private:
  void serve(std::span<std::uint8_t> buffer, IoHandler& handler);

  UdpOptions options_;
  asio::ip::udp::socket socket_;
  asio::ip::udp::endpoint remote_;
  asio::ip::udp::endpoint sender_;
  std::vector<std::uint8_t> datagram_;
  std::size_t datagram_size_ = 0;
  std::size_t datagram_pos_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace palpa::transport
