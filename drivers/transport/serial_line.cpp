#include "drivers/transport/serial_line.hpp"

#include <fcntl.h>
#include <linux/serial.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "palpa/errno_text.hpp"

namespace palpa::transport {
namespace {

// The kernel's struct termios2 (include/uapi/asm-generic/termbits.h). <asm/termbits.h> cannot be
// included next to glibc's <termios.h> (which Asio pulls in), so the layout is restated here; the
// ioctl numbers TCGETS2/TCSETS2 come from <sys/ioctl.h> and size-check against this struct.
struct KernelTermios2 {
  tcflag_t c_iflag;
  tcflag_t c_oflag;
  tcflag_t c_cflag;
  tcflag_t c_lflag;
  cc_t c_line;
  cc_t c_cc[19];
  speed_t c_ispeed;
  speed_t c_ospeed;
};
static_assert(sizeof(KernelTermios2) == 44, "struct termios2 layout");

// BOTHER: "speed in c_ispeed/c_ospeed" (asm-generic value; x86, ARM, RISC-V).
constexpr tcflag_t kBother = 0010000;
constexpr unsigned kIbshift = 16;  // CBAUD to CIBAUD
constexpr unsigned long kTcgets2 = _IOR('T', 0x2A, KernelTermios2);
constexpr unsigned long kTcsets2 = _IOW('T', 0x2B, KernelTermios2);

Unexpected<Error> os_fail(const std::string& name, const char* step, int e) {
  return fail(name + ": " + step + ": " + errno_text(e));
}

}  // namespace

Result<SerialLineReport> configure_serial_fd(int fd, const SerialLineOptions& options,
                                             const std::string& name) {
  if (options.baud == 0) {
    return fail(name + ": baud rate must be positive");
  }
  if (options.stop_bits != 1 && options.stop_bits != 2) {
    return fail(name + ": stop bits must be 1 or 2, got " + std::to_string(options.stop_bits));
  }
  if (::isatty(fd) != 1) {
    return fail(name + ": not a terminal device");
  }

  termios t{};
  if (::tcgetattr(fd, &t) != 0) {
    return os_fail(name, "tcgetattr", errno);
  }
  ::cfmakeraw(&t);
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY | INPCK | ISTRIP);
  t.c_iflag |= IGNBRK;
  t.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS | HUPCL);
  t.c_cflag |= static_cast<tcflag_t>(CS8 | CLOCAL | CREAD);
  if (options.stop_bits == 2) {
    t.c_cflag |= static_cast<tcflag_t>(CSTOPB);
  }
  // The descriptor is non-blocking and driven by epoll: a read returns what has arrived, at least
  // one byte when the descriptor reports readable. Deadlines are the session's timers, not VTIME.
  t.c_cc[VMIN] = 1;
  t.c_cc[VTIME] = 0;
  if (::tcsetattr(fd, TCSANOW, &t) != 0) {
    return os_fail(name, "tcsetattr", errno);
  }

  // Any rate, standard or not, through termios2 with BOTHER: the kernel picks the nearest divisor
  // the UART offers and reports the rate it set.
  KernelTermios2 t2{};
  if (::ioctl(fd, kTcgets2, &t2) != 0) {
    return os_fail(name, "TCGETS2", errno);
  }
  t2.c_cflag &= ~static_cast<tcflag_t>(CBAUD | (CBAUD << kIbshift));
  t2.c_cflag |= kBother | (kBother << kIbshift);
  t2.c_ispeed = options.baud;
  t2.c_ospeed = options.baud;
  if (::ioctl(fd, kTcsets2, &t2) != 0) {
    return os_fail(name, ("TCSETS2 " + std::to_string(options.baud) + " baud").c_str(), errno);
  }
  KernelTermios2 back{};
  if (::ioctl(fd, kTcgets2, &back) != 0) {
    return os_fail(name, "TCGETS2", errno);
  }
  SerialLineReport report;
  report.baud = back.c_ospeed;
  // A UART divisor rarely hits the rate exactly; more than 3 % off breaks 8N1 framing.
  const double ratio = static_cast<double>(back.c_ospeed) / static_cast<double>(options.baud);
  if (ratio < 0.97 || ratio > 1.03) {
    return fail(name + ": asked for " + std::to_string(options.baud) + " baud, driver set " +
                std::to_string(back.c_ospeed));
  }
  if ((back.c_cflag & CSIZE) != CS8 || (back.c_cflag & PARENB) != 0 ||
      ((back.c_cflag & CSTOPB) != 0) != (options.stop_bits == 2)) {
    return fail(name + ": driver did not keep 8 data bits, no parity, " +
                std::to_string(options.stop_bits) + " stop bit(s)");
  }

  if (options.low_latency) {
    serial_struct ser{};
    if (::ioctl(fd, TIOCGSERIAL, &ser) != 0) {
      report.note =
          "low latency not offered by the driver (TIOCGSERIAL: " + errno_text(errno) + ")";
    } else {
      ser.flags |= static_cast<int>(ASYNC_LOW_LATENCY);
      if (::ioctl(fd, TIOCSSERIAL, &ser) != 0) {
        report.note = "low latency refused (TIOCSSERIAL: " + errno_text(errno) + ")";
      } else if (::ioctl(fd, TIOCGSERIAL, &ser) == 0 &&
                 (ser.flags & static_cast<int>(ASYNC_LOW_LATENCY)) != 0) {
        report.low_latency = true;
      } else {
        report.note = "low latency accepted but not kept by the driver";
      }
    }
  }
  if (::tcflush(fd, TCIOFLUSH) != 0) {
    return os_fail(name, "tcflush", errno);
  }
  return report;
}

Result<SerialLine> open_serial_line(asio::io_context& io, const SerialLineOptions& options) {
  const std::string& name = options.device;
  if (name.empty()) {
    return fail("serial line: no device given");
  }
  const int fd = ::open(name.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return os_fail(name, "open", errno);
  }
  auto report = configure_serial_fd(fd, options, name);
  if (!report) {
    ::close(fd);
    return fail(report.error());
  }
  asio::posix::stream_descriptor stream(io);
  error_code ec;
  stream.assign(fd, ec);
  if (ec) {
    ::close(fd);
    return fail(name + ": assign to io_context: " + ec.message());
  }
  return SerialLine{std::move(stream), std::move(report).value()};
}

Status flush_serial(asio::posix::stream_descriptor& stream) {
  if (!stream.is_open()) {
    return fail("flush: serial line is closed");
  }
  if (::tcflush(stream.native_handle(), TCIOFLUSH) != 0) {
    return fail(std::string("flush: tcflush: ") + errno_text(errno));
  }
  return {};
}

}  // namespace palpa::transport
