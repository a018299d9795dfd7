// The transport a device session talks through: an asynchronous byte stream (TCP, serial, CAN) or a
// datagram link presented as one (UDP). A replay transport can feed a session from a capture
// through the same interface, and a recorder taps every byte in both directions (set_tap).
//
// Transports are created with std::make_shared: every completion handler holds the transport alive,
// so a session may drop its pointer while operations are still pending. Handlers run on the
// io_context the transport was made with; a transport is used from that one thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "palpa/asio.hpp"

namespace palpa::transport {

using Clock = std::chrono::steady_clock;

enum class Direction : std::uint8_t { kReceived, kSent };

// Called with every chunk read or written, when the operation completes, before the user's handler.
// The span is valid only during the call. Timestamps are steady_clock; a recorder that needs wall
// time maps them with one offset taken when it starts.
using Tap = std::function<void(Direction, std::span<const std::uint8_t>, Clock::time_point)>;

// Called once per connection when the link ends under the session: a read or write completing with
// end of file or another failure (connection reset, broken pipe, an I/O error) while the transport
// is open — not with operation_aborted, and not after the session's own close(). For a recorder,
// which writes the end into the capture (docs/capture.md).
using EndTap = std::function<void(const error_code&, Clock::time_point)>;

using ConnectHandler = std::function<void(error_code)>;
using IoHandler = std::function<void(error_code, std::size_t)>;

class ByteTransport : public std::enable_shared_from_this<ByteTransport> {
 public:
  virtual ~ByteTransport() = default;
  ByteTransport(const ByteTransport&) = delete;
  ByteTransport& operator=(const ByteTransport&) = delete;

  // Opens the link (closing a previous one first). The handler runs exactly once.
  void async_connect(ConnectHandler handler);
  // Reads at least one byte into `buffer` (which the caller keeps alive until the handler runs).
  void async_read_some(std::span<std::uint8_t> buffer, IoHandler handler);
  // Writes all of `bytes` (kept alive by the caller until the handler runs). Only one write at a
  // time. A datagram transport sends them as one datagram.
  void async_write(std::span<const std::uint8_t> bytes, IoHandler handler);
  // Closes the link; pending operations complete with operation_aborted. Safe to call twice.
  virtual void close() = 0;
  // Ends the sending direction (TCP FIN) and keeps reading, for a graceful close; a no-op where the
  // link has no such notion.
  virtual void shutdown_send() {}
  virtual bool is_open() const = 0;
  // Bytes that have arrived and no read has taken yet, without waiting (bytes_waiting.hpp); 0
  // where the link cannot tell (CAN, a replay's stream).
  virtual std::size_t bytes_waiting() noexcept { return 0; }
  // "tcp 127.0.0.1:1000", "udp …", "serial /dev/ttyS0 115200", "can vcan0 tx 0x001"
  virtual std::string describe() const = 0;

  void set_tap(Tap tap) { tap_ = std::move(tap); }
  void set_end_tap(EndTap tap) { end_tap_ = std::move(tap); }

 protected:
  ByteTransport() = default;
  virtual void do_connect(ConnectHandler handler) = 0;
  virtual void do_read_some(std::span<std::uint8_t> buffer, IoHandler handler) = 0;
  virtual void do_write(std::span<const std::uint8_t> bytes, IoHandler handler) = 0;

 private:
  void ended(const error_code& ec);

  Tap tap_;
  EndTap end_tap_;
  bool ended_ = false;  // end_tap_ ran for this connection
};

}  // namespace palpa::transport
