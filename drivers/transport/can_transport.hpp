// WSG 50 over SocketCAN (protocols.md §1.10): a raw CAN socket on an interface, the byte stream cut
// into 8-byte frames by can_framing. Needs a kernel with PF_CAN (connect fails with the errno of
// socket() otherwise: address_family_not_supported on a kernel without it).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/transport/byte_transport.hpp"
#include "drivers/transport/can_framing.hpp"

namespace palpa::transport {

struct CanOptions {
  std::string interface = "can0";
  CanIds ids;
};

class CanTransport final : public ByteTransport {
 public:
  static std::shared_ptr<CanTransport> create(asio::io_context& io, CanOptions options);

  void close() override;
  bool is_open() const override { return stream_.has_value() && stream_->is_open(); }
  std::string describe() const override;
  // Why the last connect failed ("socket(PF_CAN): Address family not supported by protocol").
  const std::string& last_error() const noexcept { return last_error_; }

  CanTransport(asio::io_context& io, CanOptions options);  // for make_shared; use create()

 protected:
  void do_connect(ConnectHandler handler) override;
  void do_read_some(std::span<std::uint8_t> buffer, IoHandler handler) override;
  void do_write(std::span<const std::uint8_t> bytes, IoHandler handler) override;

 private:
  void write_next(const std::shared_ptr<std::vector<CanFrame>>& frames, std::size_t index,
                  std::size_t total, IoHandler handler);

  asio::io_context& io_;
  CanOptions options_;
  std::optional<asio::posix::stream_descriptor> stream_;
  std::array<std::uint8_t, kLinuxCanFrameSize> rx_raw_{};
  std::array<std::uint8_t, kLinuxCanFrameSize> tx_raw_{};
  std::vector<std::uint8_t> rx_bytes_;  // stream bytes received but not yet read
  std::string last_error_;
};

}  // namespace palpa::transport
