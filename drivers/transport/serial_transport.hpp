// Serial transport for the WSG 50 (protocols.md §1.1: raw, 8 data bits, no parity, 2 stop bits,
// baud chosen by the host). The tty is opened by serial_line (shared with the fingertip sessions).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "drivers/transport/byte_transport.hpp"
#include "drivers/transport/serial_line.hpp"

namespace palpa::transport {

struct SerialOptions {
  std::string device = "/dev/ttyS0";
  std::uint32_t baud = 115200;
  int stop_bits = 2;  // §1.1: NALT sets CSTOPB
  bool low_latency = true;
};

class SerialTransport final : public ByteTransport {
 public:
  static std::shared_ptr<SerialTransport> create(asio::io_context& io, SerialOptions options);

  void close() override;
  bool is_open() const override { return stream_.has_value() && stream_->is_open(); }
  std::size_t bytes_waiting() noexcept override;
  std::string describe() const override;
  // What the last open achieved (baud read back, low latency).
  const SerialLineReport& report() const noexcept { return report_; }

  SerialTransport(asio::io_context& io, SerialOptions options);  // for make_shared; use create()

 protected:
  void do_connect(ConnectHandler handler) override;
  void do_read_some(std::span<std::uint8_t> buffer, IoHandler handler) override;
  void do_write(std::span<const std::uint8_t> bytes, IoHandler handler) override;

 private:
  asio::io_context& io_;
  SerialOptions options_;
  std::optional<asio::posix::stream_descriptor> stream_;
  SerialLineReport report_;
};

}  // namespace palpa::transport
