// The byte links a lock-step fingertip session runs over: a serial line (USB-wired fingers, raw 8N1,
// default 1 000 000 baud, protocols.md §2.2) or TCP to a transparent serial-to-Wi-Fi bridge (§5).
#pragma once

#include "drivers/transport/serial_line.hpp"
#include "palpa/asio.hpp"
#include "palpa/result.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

namespace palpa::tactile {

using IoHandler = std::function<void(error_code, std::size_t)>;

class FingerLink {
 public:
  FingerLink() = default;
  FingerLink(const FingerLink&) = delete;
  FingerLink& operator=(const FingerLink&) = delete;
  virtual ~FingerLink() = default;

  // (Re)opens the link; the handler runs on the io_context, never inside the call.
  virtual void async_open(std::function<void(Status)> handler) = 0;
  virtual void async_write(std::span<const std::uint8_t> bytes, IoHandler handler) = 0;
  virtual void async_read_some(std::span<std::uint8_t> bytes, IoHandler handler) = 0;
  virtual void cancel() = 0;
  // Drops bytes received and not read yet.
  virtual void flush() = 0;
  virtual void close() = 0;
  virtual bool is_open() const = 0;
  virtual std::string describe() const = 0;  // "serial /dev/ttyUSB0", "tcp 10.0.0.5:2000"
  // What the last open achieved beyond the essentials, e.g. low latency refused. Empty if nothing.
  virtual std::string open_note() const { return {}; }
};

class SerialFingerLink final : public FingerLink {
 public:
  SerialFingerLink(asio::io_context& io, transport::SerialLineOptions options);
  void async_open(std::function<void(Status)> handler) override;
  void async_write(std::span<const std::uint8_t> bytes, IoHandler handler) override;
  void async_read_some(std::span<std::uint8_t> bytes, IoHandler handler) override;
  void cancel() override;
  void flush() override;
  void close() override;
  bool is_open() const override { return stream_.is_open(); }
  std::string describe() const override { return "serial " + options_.device; }
  std::string open_note() const override { return note_; }

 private:
  asio::io_context& io_;
  transport::SerialLineOptions options_;
  asio::posix::stream_descriptor stream_;
  std::string note_;
};

class TcpFingerLink final : public FingerLink {
 public:
  TcpFingerLink(asio::io_context& io, std::string host, std::uint16_t port);
  void async_open(std::function<void(Status)> handler) override;
  void async_write(std::span<const std::uint8_t> bytes, IoHandler handler) override;
  void async_read_some(std::span<std::uint8_t> bytes, IoHandler handler) override;
  void cancel() override;
  void flush() override;
  void close() override;
  bool is_open() const override { return socket_.is_open(); }
  std::string describe() const override;

 private:
  std::string host_;
  std::uint16_t port_;
  asio::ip::tcp::resolver resolver_;
  asio::ip::tcp::socket socket_;
};

}  // namespace palpa::tactile
