// A tty opened raw for asynchronous I/O: 8 data bits, no parity, 1 or 2 stop bits, no flow control,
// any baud rate the driver accepts (non-standard ones such as 1 000 000 through termios2/BOTHER),
// and the driver's low-latency mode where it offers one.
//
// Users: the fingertip sessions (8N1, default 1 000 000 baud, protocols.md §2.2) and the WSG 50
// serial transport (2 stop bits, protocols.md §1.1).
#pragma once

#include "palpa/asio.hpp"
#include "palpa/result.hpp"

#include <cstdint>
#include <string>

namespace palpa::transport {

struct SerialLineOptions {
  std::string device;  // e.g. "/dev/ttyUSB0"
  std::uint32_t baud = 1'000'000;
  int stop_bits = 1;        // 1 or 2
  bool low_latency = true;  // ask for ASYNC_LOW_LATENCY (setserial's low_latency)
};

// What the open achieved beyond the mandatory settings. A refused low-latency request is reported
// here, not as an error: ptys and many USB adapters do not offer it.
struct SerialLineReport {
  std::uint32_t baud = 0;    // as read back from the driver
  bool low_latency = false;  // true when ASYNC_LOW_LATENCY is set after the open
  std::string note;          // why low latency is off, when it was asked for and is off
};

struct SerialLine {
  asio::posix::stream_descriptor stream;
  SerialLineReport report;
};

// Opens and configures `options.device`, non-blocking, close-on-exec, not the controlling tty.
// Errors name the device and the step that failed ("/dev/ttyUSB0: open: No such file or
// directory").
Result<SerialLine> open_serial_line(asio::io_context& io, const SerialLineOptions& options);

// Same settings applied to an already open tty file descriptor (e.g. one end of an openpty pair);
// `name` is used in messages. On success the caller still owns `fd`.
Result<SerialLineReport> configure_serial_fd(int fd, const SerialLineOptions& options,
                                             const std::string& name);

// Discards bytes received but not read and bytes written but not sent (tcflush TCIOFLUSH): after a
// timeout or a short read the next exchange starts clean.
Status flush_serial(asio::posix::stream_descriptor& stream);

}  // namespace palpa::transport
