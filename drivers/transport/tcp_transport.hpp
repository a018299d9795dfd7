// TCP client transport (the WSG 50's default link, protocols.md §1.1: the device is the server).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "drivers/transport/byte_transport.hpp"

namespace palpa::transport {

struct TcpOptions {
  std::string host = "192.168.1.20";  // a name or an address
  std::uint16_t port = 1000;
  bool no_delay = true;  // small request frames must not wait for Nagle
};

class TcpTransport final : public ByteTransport {
 public:
  static std::shared_ptr<TcpTransport> create(asio::io_context& io, TcpOptions options);

  void close() override;
  void shutdown_send() override;
  bool is_open() const override { return socket_.is_open(); }
  std::size_t bytes_waiting() noexcept override;
  std::string describe() const override;

  // Only for make_shared; use create().
  TcpTransport(asio::io_context& io, TcpOptions options);

 protected:
  void do_connect(ConnectHandler handler) override;
  void do_read_some(std::span<std::uint8_t> buffer, IoHandler handler) override;
  void do_write(std::span<const std::uint8_t> bytes, IoHandler handler) override;

 private:
  TcpOptions options_;
  asio::ip::tcp::resolver resolver_;
  asio::ip::tcp::socket socket_;
};

}  // namespace palpa::transport
