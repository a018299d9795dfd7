#include "drivers/transport/tcp_transport.hpp"

#include "drivers/transport/bytes_waiting.hpp"
#include "drivers/transport/tcp_congestion.hpp"

namespace palpa::transport {

std::shared_ptr<TcpTransport> TcpTransport::create(asio::io_context& io, TcpOptions options) {
  return std::make_shared<TcpTransport>(io, std::move(options));
}

TcpTransport::TcpTransport(asio::io_context& io, TcpOptions options)
    : options_(std::move(options)), resolver_(io), socket_(io) {}

std::string TcpTransport::describe() const {
  return "tcp " + options_.host + ":" + std::to_string(options_.port);
}

std::size_t TcpTransport::bytes_waiting() noexcept {
  return socket_.is_open() ? bytes_waiting_on(socket_.native_handle()) : 0;
}

void TcpTransport::close() {
  resolver_.cancel();
  error_code ignored;
  socket_.shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
  socket_.close(ignored);
}

void TcpTransport::shutdown_send() {
  error_code ignored;
  socket_.shutdown(asio::ip::tcp::socket::shutdown_send, ignored);
}

void TcpTransport::do_connect(ConnectHandler handler) {
  close();
  auto self = std::static_pointer_cast<TcpTransport>(shared_from_this());
  resolver_.async_resolve(
      options_.host, std::to_string(options_.port), asio::ip::resolver_base::numeric_service,
      [self, h = std::move(handler)](error_code ec,
                                     const asio::ip::tcp::resolver::results_type& results) mutable {
        if (ec) {
          h(ec);
          return;
        }
        asio::async_connect(
            self->socket_, results,
            [self, h = std::move(h)](error_code ec2, const asio::ip::tcp::endpoint&) {
              if (!ec2 && self->options_.no_delay) {
                self->socket_.set_option(asio::ip::tcp::no_delay(true), ec2);
              }
              if (!ec2) {
                // Segments leave at once, not on a pacing timer (tcp_congestion.hpp). Refused (not
                // in the kernel's allowed list), the link works as well, only paced.
                (void)use_device_congestion_control(self->socket_.native_handle());
              }
              h(ec2);
            });
      });
}

void TcpTransport::do_read_some(std::span<std::uint8_t> buffer, IoHandler handler) {
  socket_.async_read_some(asio::buffer(buffer.data(), buffer.size()), std::move(handler));
}

void TcpTransport::do_write(std::span<const std::uint8_t> bytes, IoHandler handler) {
  asio::async_write(socket_, asio::buffer(bytes.data(), bytes.size()), std::move(handler));
}

}  // namespace palpa::transport
