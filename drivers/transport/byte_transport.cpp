#include "drivers/transport/byte_transport.hpp"

namespace palpa::transport {

void ByteTransport::async_connect(ConnectHandler handler) { do_connect(std::move(handler)); }

void ByteTransport::async_read_some(std::span<std::uint8_t> buffer, IoHandler handler) {
  do_read_some(buffer, [self = shared_from_this(), buffer, h = std::move(handler)](error_code ec, std::size_t n) {
    if (n > 0 && self->tap_) {
      self->tap_(Direction::kReceived, buffer.first(n), Clock::now());
    }
    h(ec, n);
  });
}

void ByteTransport::async_write(std::span<const std::uint8_t> bytes, IoHandler handler) {
  do_write(bytes, [self = shared_from_this(), bytes, h = std::move(handler)](error_code ec, std::size_t n) {
    if (n > 0 && self->tap_) {
      self->tap_(Direction::kSent, bytes.first(n), Clock::now());
    }
    h(ec, n);
  });
}

}  // namespace palpa::transport
