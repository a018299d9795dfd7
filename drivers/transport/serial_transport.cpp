#include "drivers/transport/serial_transport.hpp"

#include "drivers/transport/bytes_waiting.hpp"

namespace palpa::transport {

std::shared_ptr<SerialTransport> SerialTransport::create(asio::io_context& io,
                                                         SerialOptions options) {
  return std::make_shared<SerialTransport>(io, std::move(options));
}

SerialTransport::SerialTransport(asio::io_context& io, SerialOptions options)
    : io_(io), options_(std::move(options)) {}

std::size_t SerialTransport::bytes_waiting() noexcept {
  return is_open() ? bytes_waiting_on(stream_->native_handle()) : 0;
}

std::string SerialTransport::describe() const {
  return "serial " + options_.device + " " + std::to_string(options_.baud) + " 8N" +
         std::to_string(options_.stop_bits);
}

void SerialTransport::close() {
  if (stream_) {
    error_code ignored;
    stream_->close(ignored);
  }
}

void SerialTransport::do_connect(ConnectHandler handler) {
  close();
  stream_.reset();
  SerialLineOptions line{options_.device, options_.baud, options_.stop_bits, options_.low_latency};
  auto opened = open_serial_line(io_, line);
  error_code ec;
  if (opened) {
    report_ = opened->report;
    stream_.emplace(std::move(opened->stream));
  } else {
    ec = asio::error::make_error_code(asio::error::not_found);
    report_ = SerialLineReport{};
    report_.note = opened.error().message;
  }
  asio::post(io_, [h = std::move(handler), ec] { h(ec); });
}

void SerialTransport::do_read_some(std::span<std::uint8_t> buffer, IoHandler handler) {
  if (!stream_) {
    asio::post(io_, [h = std::move(handler)] { h(asio::error::bad_descriptor, 0); });
    return;
  }
  stream_->async_read_some(asio::buffer(buffer.data(), buffer.size()), std::move(handler));
}

void SerialTransport::do_write(std::span<const std::uint8_t> bytes, IoHandler handler) {
  if (!stream_) {
    asio::post(io_, [h = std::move(handler)] { h(asio::error::bad_descriptor, 0); });
    return;
  }
  asio::async_write(*stream_, asio::buffer(bytes.data(), bytes.size()), std::move(handler));
}

}  // namespace palpa::transport
