#include "drivers/tactile/link.hpp"

#include "drivers/transport/tcp_congestion.hpp"

#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <utility>

namespace palpa::tactile {
namespace {

error_code errno_code(int e) {
  return error_code(e, asio::error::get_system_category());
}

// One read(2)/recv(2)/write(2)/send(2) on a non-blocking descriptor, retried on EINTR: EAGAIN is
// "nothing now" (0), end of stream (a read of 0 bytes) is asio's eof, anything else an error.
template <class Call>
std::size_t now(int fd, bool reading, error_code& ec, Call call) {
  ec = {};
  if (fd < 0) {
    ec = asio::error::bad_descriptor;
    return 0;
  }
  ssize_t r = 0;
  do {
    r = call();
  } while (r < 0 && errno == EINTR);
  if (r > 0) {
    return static_cast<std::size_t>(r);
  }
  if (r == 0) {
    if (reading) {
      ec = asio::error::eof;
    }
    return 0;
  }
  if (errno != EAGAIN && errno != EWOULDBLOCK) {
    ec = errno_code(errno);
  }
  return 0;
}

}  // namespace

SerialFingerLink::SerialFingerLink(asio::io_context& io, transport::SerialLineOptions options)
    : io_(io), options_(std::move(options)), stream_(io) {}

SerialFingerLink::~SerialFingerLink() {
  close();
}

void SerialFingerLink::async_open(std::function<void(Status)> handler) {
  close();
  auto line = transport::open_serial_line(io_, options_);
  Status status;
  if (line) {
    // Opened O_NONBLOCK; kept out of the reactor until an asynchronous operation needs it.
    fd_ = line->stream.release();
    note_ = line->report.note;
  } else {
    status = fail(line.error());
  }
  asio::post(io_, [handler = std::move(handler), status]() { handler(status); });
}

error_code SerialFingerLink::watch() {
  error_code ec;
  if (!stream_.is_open()) {
    if (fd_ < 0) {
      return asio::error::bad_descriptor;
    }
    stream_.assign(fd_, ec);
  }
  return ec;
}

void SerialFingerLink::async_write(std::span<const std::uint8_t> bytes, IoHandler handler) {
  if (const error_code ec = watch()) {
    asio::post(io_, [handler = std::move(handler), ec] { handler(ec, 0); });
    return;
  }
  asio::async_write(stream_, asio::buffer(bytes.data(), bytes.size()), std::move(handler));
}

void SerialFingerLink::async_read_some(std::span<std::uint8_t> bytes, IoHandler handler) {
  if (const error_code ec = watch()) {
    asio::post(io_, [handler = std::move(handler), ec] { handler(ec, 0); });
    return;
  }
  stream_.async_read_some(asio::buffer(bytes.data(), bytes.size()), std::move(handler));
}

std::size_t SerialFingerLink::try_write(std::span<const std::uint8_t> bytes, error_code& ec) {
  return now(fd_, false, ec, [&] { return ::write(fd_, bytes.data(), bytes.size()); });
}

std::size_t SerialFingerLink::try_read(std::span<std::uint8_t> bytes, error_code& ec) {
  return now(fd_, true, ec, [&] { return ::read(fd_, bytes.data(), bytes.size()); });
}

void SerialFingerLink::idle() {
  if (stream_.is_open()) {
    (void)stream_.release();
  }
}

void SerialFingerLink::cancel() {
  error_code ec;
  if (stream_.is_open()) {
    stream_.cancel(ec);
  }
}

void SerialFingerLink::flush() {
  if (fd_ >= 0) {
    (void)::tcflush(fd_, TCIOFLUSH);
  }
}

void SerialFingerLink::close() {
  idle();  // pending operations end with operation_aborted, as a close would do
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

TcpFingerLink::TcpFingerLink(asio::io_context& io, std::string host, std::uint16_t port)
    : io_(io), host_(std::move(host)), port_(port), resolver_(io), socket_(io) {}

TcpFingerLink::~TcpFingerLink() {
  close();
}

std::string TcpFingerLink::describe() const {
  return "tcp " + host_ + ":" + std::to_string(port_);
}

void TcpFingerLink::async_open(std::function<void(Status)> handler) {
  close();
  resolver_.async_resolve(
      host_, std::to_string(port_),
      [this, handler = std::move(handler)](
          error_code ec, const asio::ip::tcp::resolver::results_type& results) mutable {
        if (ec) {
          handler(fail(describe() + ": resolve: " + ec.message()));
          return;
        }
        asio::async_connect(
            socket_, results,
            [this, handler = std::move(handler)](error_code cec,
                                                 const asio::ip::tcp::endpoint& to) {
              if (cec) {
                close();
                handler(fail(describe() + ": connect: " + cec.message()));
                return;
              }
              // One request byte per frame: Nagle would hold it back.
              error_code ignored;
              socket_.set_option(asio::ip::tcp::no_delay(true), ignored);
              // And not paced either (transport/tcp_congestion.hpp); refused, the
              // link works as well.
              (void)transport::use_device_congestion_control(socket_.native_handle());
              protocol_ = to.protocol();
              fd_ = socket_.native_handle();
              handler(Status{});
            });
      });
}

error_code TcpFingerLink::watch() {
  error_code ec;
  if (!socket_.is_open()) {
    if (fd_ < 0) {
      return asio::error::bad_descriptor;
    }
    socket_.assign(protocol_, fd_, ec);
  }
  return ec;
}

void TcpFingerLink::async_write(std::span<const std::uint8_t> bytes, IoHandler handler) {
  if (const error_code ec = watch()) {
    asio::post(io_, [handler = std::move(handler), ec] { handler(ec, 0); });
    return;
  }
  asio::async_write(socket_, asio::buffer(bytes.data(), bytes.size()), std::move(handler));
}

void TcpFingerLink::async_read_some(std::span<std::uint8_t> bytes, IoHandler handler) {
  if (const error_code ec = watch()) {
    asio::post(io_, [handler = std::move(handler), ec] { handler(ec, 0); });
    return;
  }
  socket_.async_read_some(asio::buffer(bytes.data(), bytes.size()), std::move(handler));
}

std::size_t TcpFingerLink::try_write(std::span<const std::uint8_t> bytes, error_code& ec) {
  return now(fd_, false, ec,
             [&] { return ::send(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT | MSG_NOSIGNAL); });
}

std::size_t TcpFingerLink::try_read(std::span<std::uint8_t> bytes, error_code& ec) {
  return now(fd_, true, ec, [&] { return ::recv(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT); });
}

void TcpFingerLink::idle() {
  if (fd_ >= 0 && socket_.is_open()) {
    error_code ec;
    (void)socket_.release(ec);
  }
}

void TcpFingerLink::cancel() {
  error_code ec;
  resolver_.cancel();
  if (socket_.is_open()) {
    socket_.cancel(ec);
  }
}

void TcpFingerLink::flush() {
  std::array<std::uint8_t, 256> sink{};
  error_code ec;
  while (fd_ >= 0 && try_read(sink, ec) > 0) {
  }
}

void TcpFingerLink::close() {
  error_code ec;
  if (socket_.is_open()) {  // connecting, or watched: the socket owns the descriptor
    socket_.shutdown(asio::ip::tcp::socket::shutdown_both, ec);
    socket_.close(ec);
  } else if (fd_ >= 0) {
    ::shutdown(fd_, SHUT_RDWR);
    ::close(fd_);
  }
  fd_ = -1;
}

}  // namespace palpa::tactile
