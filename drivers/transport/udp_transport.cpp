#include "drivers/transport/udp_transport.hpp"

#include <algorithm>
#include <cstring>

#include "drivers/transport/bytes_waiting.hpp"
#include "drivers/transport/ip_address.hpp"

namespace palpa::transport {

std::shared_ptr<UdpTransport> UdpTransport::create(asio::io_context& io, UdpOptions options) {
  return std::make_shared<UdpTransport>(io, std::move(options));
}

UdpTransport::UdpTransport(asio::io_context& io, UdpOptions options)
    : options_(std::move(options)), socket_(io), datagram_(65536) {}

std::string UdpTransport::describe() const {
  return "udp " + options_.host + ":" + std::to_string(options_.port) + " from port " +
         std::to_string(options_.local_port);
}

asio::ip::udp::endpoint UdpTransport::local_endpoint() const {
  error_code ec;
  auto ep = socket_.local_endpoint(ec);
  return ec ? asio::ip::udp::endpoint{} : ep;
}

std::size_t UdpTransport::bytes_waiting() noexcept {
  return datagram_size_ - datagram_pos_ +
         (socket_.is_open() ? bytes_waiting_on(socket_.native_handle()) : 0);
}

void UdpTransport::close() {
  error_code ignored;
  socket_.close(ignored);
  datagram_size_ = datagram_pos_ = 0;
}

void UdpTransport::do_connect(ConnectHandler handler) {
  close();
  error_code ec;
  const auto remote_address = parse_ip_address(options_.host);
  const auto local_address = parse_ip_address(options_.local_address);
  if (!remote_address || !local_address) {
    ec = asio::error::invalid_argument;  // what asio::ip::make_address reports
  } else {
    remote_ = asio::ip::udp::endpoint(*remote_address, options_.port);
    const asio::ip::udp::endpoint local(*local_address, options_.local_port);
    socket_.open(local.protocol(), ec);
    if (!ec) {
      socket_.bind(local, ec);
    }
    if (ec) {
      close();
    }
  }
  asio::post(socket_.get_executor(), [h = std::move(handler), ec] { h(ec); });
}

void UdpTransport::serve(std::span<std::uint8_t> buffer, IoHandler& handler) {
  const std::size_t n = std::min(buffer.size(), datagram_size_ - datagram_pos_);
  std::memcpy(buffer.data(), datagram_.data() + datagram_pos_, n);
  datagram_pos_ += n;
  asio::post(socket_.get_executor(), [h = std::move(handler), n] { h(error_code{}, n); });
}

void UdpTransport::do_read_some(std::span<std::uint8_t> buffer, IoHandler handler) {
  if (datagram_pos_ < datagram_size_) {
    serve(buffer, handler);
    return;
  }
  auto self = std::static_pointer_cast<UdpTransport>(shared_from_this());
  socket_.async_receive_from(
      asio::buffer(datagram_), sender_,
      [self, buffer, h = std::move(handler)](error_code ec, std::size_t n) mutable {
        if (ec) {
          h(ec, 0);
          return;
        }
        if (self->sender_.address() != self->remote_.address() || n == 0) {
          ++self->dropped_;  // not from the device (NALT checks the source IP only)
          self->do_read_some(buffer, std::move(h));
          return;
        }
        self->datagram_size_ = n;
        self->datagram_pos_ = 0;
        self->serve(buffer, h);
      });
}

void UdpTransport::do_write(std::span<const std::uint8_t> bytes, IoHandler handler) {
  socket_.async_send_to(asio::buffer(bytes.data(), bytes.size()), remote_, std::move(handler));
}

}  // namespace palpa::transport
