#include "drivers/tactile/link.hpp"

#include <array>
#include <utility>

namespace palpa::tactile {

SerialFingerLink::SerialFingerLink(asio::io_context& io, transport::SerialLineOptions options)
    : io_(io), options_(std::move(options)), stream_(io) {}

void SerialFingerLink::async_open(std::function<void(Status)> handler) {
  close();
  auto line = transport::open_serial_line(io_, options_);
  Status status;
  if (line) {
    stream_ = std::move(line->stream);
    note_ = line->report.note;
  } else {
    status = fail(line.error());
  }
  asio::post(io_, [handler = std::move(handler), status]() { handler(status); });
}

void SerialFingerLink::async_write(std::span<const std::uint8_t> bytes, IoHandler handler) {
  asio::async_write(stream_, asio::buffer(bytes.data(), bytes.size()), std::move(handler));
}

void SerialFingerLink::async_read_some(std::span<std::uint8_t> bytes, IoHandler handler) {
  stream_.async_read_some(asio::buffer(bytes.data(), bytes.size()), std::move(handler));
}

void SerialFingerLink::cancel() {
  error_code ec;
  stream_.cancel(ec);
}

void SerialFingerLink::flush() {
  if (stream_.is_open()) {
    (void)transport::flush_serial(stream_);
  }
}

void SerialFingerLink::close() {
  error_code ec;
  stream_.close(ec);
}

TcpFingerLink::TcpFingerLink(asio::io_context& io, std::string host, std::uint16_t port)
    : host_(std::move(host)), port_(port), resolver_(io), socket_(io) {}

std::string TcpFingerLink::describe() const { return "tcp " + host_ + ":" + std::to_string(port_); }

void TcpFingerLink::async_open(std::function<void(Status)> handler) {
  close();
  resolver_.async_resolve(
      host_, std::to_string(port_),
      [this, handler = std::move(handler)](error_code ec,
                                           asio::ip::tcp::resolver::results_type results) mutable {
        if (ec) {
          handler(fail(describe() + ": resolve: " + ec.message()));
          return;
        }
        asio::async_connect(socket_, results,
                            [this, handler = std::move(handler)](error_code cec,
                                                                 const asio::ip::tcp::endpoint&) {
                              if (cec) {
                                close();
                                handler(fail(describe() + ": connect: " + cec.message()));
                                return;
                              }
                              // One request byte per frame: Nagle would hold it back.
                              error_code ignored;
                              socket_.set_option(asio::ip::tcp::no_delay(true), ignored);
                              handler(Status{});
                            });
      });
}

void TcpFingerLink::async_write(std::span<const std::uint8_t> bytes, IoHandler handler) {
  asio::async_write(socket_, asio::buffer(bytes.data(), bytes.size()), std::move(handler));
}

void TcpFingerLink::async_read_some(std::span<std::uint8_t> bytes, IoHandler handler) {
  socket_.async_read_some(asio::buffer(bytes.data(), bytes.size()), std::move(handler));
}

void TcpFingerLink::cancel() {
  error_code ec;
  resolver_.cancel();
  socket_.cancel(ec);
}

void TcpFingerLink::flush() {
  if (!socket_.is_open()) {
    return;
  }
  error_code ec;
  std::array<std::uint8_t, 256> sink{};
  while (socket_.available(ec) > 0 && !ec) {
    socket_.read_some(asio::buffer(sink), ec);
  }
}

void TcpFingerLink::close() {
  error_code ec;
  socket_.shutdown(asio::ip::tcp::socket::shutdown_both, ec);
  socket_.close(ec);
}

}  // namespace palpa::tactile
