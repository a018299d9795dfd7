// The byte links a lock-step fingertip session runs over: a serial line (USB-wired fingers, raw
// 8N1, default 1 000 000 baud, protocols.md §2.2) or TCP to a transparent serial-to-Wi-Fi bridge
// (§5).
#pragma once

#include "drivers/transport/byte_transport.hpp"
#include "drivers/transport/bytes_waiting.hpp"
#include "drivers/transport/serial_line.hpp"
#include "palpa/asio.hpp"
#include "palpa/result.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

namespace palpa::tactile {

using transport::IoHandler;  // the completion of a read or write, as for every byte link

// Not a transport::ByteTransport: the lock-step exchange (§2.3) adds a non-blocking path for its
// one-byte requests and their frames (try_write, try_read, idle: out of the reactor between frames)
// and flushes stale bytes on recovery; a ByteTransport is shared-owned by its handlers and tapped
// in its base. A replay serves both from one recorded stream (capture/replay_session.hpp).
class FingerLink {
 public:
  FingerLink() = default;
  FingerLink(const FingerLink&) = delete;
  FingerLink& operator=(const FingerLink&) = delete;
  virtual ~FingerLink() = default;

  // (Re)opens the link; the handler runs on the io_context, never inside the call.
  virtual void async_open(std::function<void(Status)> handler) = 0;
  virtual void async_write(std::span<const std::uint8_t> bytes, IoHandler handler) = 0;
  // Writes what the link takes now without blocking and returns how much that was (0: it would
  // block, or the link has no such path, e.g. a replay: use async_write). Saves the posted
  // completion and the extra reactor turn of async_write for the one-byte requests.
  virtual std::size_t try_write(std::span<const std::uint8_t> bytes, error_code& ec) {
    (void)bytes;
    ec = {};
    return 0;
  }
  virtual void async_read_some(std::span<std::uint8_t> bytes, IoHandler handler) = 0;
  // Reads what has arrived without waiting (0: nothing, or no such path: use async_read_some).
  virtual std::size_t try_read(std::span<std::uint8_t> bytes, error_code& ec) {
    (void)bytes;
    ec = {};
    return 0;
  }
  // Nothing asynchronous is pending, and until the next asynchronous call only try_read and
  // try_write will be used: the link may leave the reactor, so that bytes arriving no longer wake
  // the io_context's thread (registered, a descriptor wakes it at every arrival, wanted or not).
  virtual void idle() {}
  virtual void cancel() = 0;
  // Drops bytes received and not read yet.
  virtual void flush() = 0;
  virtual void close() = 0;
  virtual bool is_open() const = 0;
  // Bytes that have arrived and no read has taken yet, without waiting
  // (transport/bytes_waiting.hpp); 0 where the link cannot tell (a replay's stream).
  virtual std::size_t bytes_waiting() noexcept { return 0; }
  virtual std::string describe() const = 0;  // "serial /dev/ttyUSB0", "tcp 10.0.0.5:2000"
  // What the last open achieved beyond the essentials, e.g. low latency refused. Empty if nothing.
  virtual std::string open_note() const { return {}; }
};

class SerialFingerLink final : public FingerLink {
 public:
  SerialFingerLink(asio::io_context& io, transport::SerialLineOptions options);
  ~SerialFingerLink() override;
  void async_open(std::function<void(Status)> handler) override;
  void async_write(std::span<const std::uint8_t> bytes, IoHandler handler) override;
  std::size_t try_write(std::span<const std::uint8_t> bytes, error_code& ec) override;
  void async_read_some(std::span<std::uint8_t> bytes, IoHandler handler) override;
  std::size_t try_read(std::span<std::uint8_t> bytes, error_code& ec) override;
  void idle() override;
  void cancel() override;
  void flush() override;
  void close() override;
  bool is_open() const override { return fd_ >= 0; }
  std::size_t bytes_waiting() noexcept override { return transport::bytes_waiting_on(fd_); }
  std::string describe() const override { return "serial " + options_.device; }
  std::string open_note() const override { return note_; }

 private:
  error_code watch();  // into the reactor, for an asynchronous operation

  asio::io_context& io_;
  transport::SerialLineOptions options_;
  int fd_ = -1;                            // the open tty (non-blocking), owned
  asio::posix::stream_descriptor stream_;  // fd_ while watched by the reactor, else closed
  std::string note_;
};

class TcpFingerLink final : public FingerLink {
 public:
  TcpFingerLink(asio::io_context& io, std::string host, std::uint16_t port);
  ~TcpFingerLink() override;
  void async_open(std::function<void(Status)> handler) override;
  void async_write(std::span<const std::uint8_t> bytes, IoHandler handler) override;
  std::size_t try_write(std::span<const std::uint8_t> bytes, error_code& ec) override;
  void async_read_some(std::span<std::uint8_t> bytes, IoHandler handler) override;
  std::size_t try_read(std::span<std::uint8_t> bytes, error_code& ec) override;
  void idle() override;
  void cancel() override;
  void flush() override;
  void close() override;
  bool is_open() const override { return fd_ >= 0 || socket_.is_open(); }
  std::size_t bytes_waiting() noexcept override { return transport::bytes_waiting_on(fd_); }
  std::string describe() const override;

 private:
  error_code watch();  // into the reactor, for an asynchronous operation

  asio::io_context& io_;
  std::string host_;
  std::uint16_t port_;
  asio::ip::tcp::resolver resolver_;
  asio::ip::tcp::socket socket_;  // connecting, or the connection while watched by the reactor
  int fd_ = -1;                   // the connection once connected, owned by socket_ while watched
  asio::ip::tcp protocol_ = asio::ip::tcp::v4();
};

}  // namespace palpa::tactile
