#include "drivers/transport/byte_transport.hpp"

namespace palpa::transport {

void ByteTransport::async_connect(ConnectHandler handler) {
  ended_ = false;
  do_connect(std::move(handler));
}

void ByteTransport::ended(const error_code& ec) {
  if (ec && ec != asio::error::operation_aborted && end_tap_ && !ended_ && is_open()) {
    ended_ = true;
    end_tap_(ec, Clock::now());
  }
}

void ByteTransport::async_read_some(std::span<std::uint8_t> buffer, IoHandler handler) {
  do_read_some(buffer, [self = shared_from_this(), buffer, h = std::move(handler)](error_code ec,
                                                                                   std::size_t n) {
    if (n > 0 && self->tap_) {
      self->tap_(Direction::kReceived, buffer.first(n), Clock::now());
    }
    self->ended(ec);
    h(ec, n);
  });
}

void ByteTransport::async_write(std::span<const std::uint8_t> bytes, IoHandler handler) {
  do_write(bytes, [self = shared_from_this(), bytes, h = std::move(handler)](error_code ec,
                                                                             std::size_t n) {
    if (n > 0 && self->tap_) {
      self->tap_(Direction::kSent, bytes.first(n), Clock::now());
    }
    self->ended(ec);
    h(ec, n);
  });
}

}  // namespace palpa::transport
