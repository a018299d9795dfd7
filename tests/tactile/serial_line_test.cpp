// drivers/transport/serial_line on a pseudo-terminal: the settings it promises, bytes both ways
// through Asio, and errors that name the device.
#include "drivers/transport/serial_line.hpp"

#include <gtest/gtest.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <string>

namespace {

using palpa::transport::SerialLineOptions;

struct Pty {
  int master = -1;
  int slave = -1;
  std::string name;
  Pty() {
    if (::openpty(&master, &slave, nullptr, nullptr, nullptr) == 0) {
      name = ::ttyname(slave);
    }
  }
  ~Pty() {
    if (master >= 0) {
      ::close(master);
    }
    if (slave >= 0) {
      ::close(slave);
    }
  }
};

TEST(TactileSerialLine, OpensPtyRawWithTwoStopBitsAtOneMegabaud) {
  Pty pty;
  ASSERT_FALSE(pty.name.empty());
  palpa::asio::io_context io;
  SerialLineOptions options{pty.name, 1'000'000, 2, true};
  auto line = palpa::transport::open_serial_line(io, options);
  ASSERT_TRUE(line.ok()) << line.error().message;
  EXPECT_EQ(line->report.baud, 1'000'000u);
  // A pty has no serial_struct: low latency is reported off with a reason, and the open succeeds.
  EXPECT_FALSE(line->report.low_latency);
  EXPECT_NE(line->report.note.find("low latency"), std::string::npos) << line->report.note;

  termios t{};
  ASSERT_EQ(::tcgetattr(line->stream.native_handle(), &t), 0);
  EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(t.c_cflag & PARENB, 0u);
  EXPECT_NE(t.c_cflag & CSTOPB, 0u);
  EXPECT_EQ(t.c_cflag & CRTSCTS, 0u);
  EXPECT_EQ(t.c_iflag & (IXON | IXOFF | ICRNL), 0u);
  EXPECT_EQ(t.c_lflag & (ICANON | ECHO | ISIG), 0u);
  EXPECT_EQ(t.c_oflag & OPOST, 0u);
  EXPECT_EQ(t.c_cc[VMIN], 1);
  EXPECT_EQ(t.c_cc[VTIME], 0);
}

TEST(TactileSerialLine, OneStopBitAndStandardRate) {
  Pty pty;
  palpa::asio::io_context io;
  auto line = palpa::transport::open_serial_line(io, {pty.name, 115'200, 1, false});
  ASSERT_TRUE(line.ok()) << line.error().message;
  EXPECT_EQ(line->report.baud, 115'200u);
  EXPECT_TRUE(line->report.note.empty());
  termios t{};
  ASSERT_EQ(::tcgetattr(line->stream.native_handle(), &t), 0);
  EXPECT_EQ(t.c_cflag & CSTOPB, 0u);
}

TEST(TactileSerialLine, RawBytesBothWaysThroughAsio) {
  Pty pty;
  palpa::asio::io_context io;
  auto line = palpa::transport::open_serial_line(io, {pty.name, 1'000'000, 1, true});
  ASSERT_TRUE(line.ok()) << line.error().message;
  // Bytes a cooked tty would translate or swallow: CR, NL, XON/XOFF, ^C, 0x00, 0xFF.
  const std::array<std::uint8_t, 8> sent{0x0D, 0x0A, 0x11, 0x13, 0x03, 0x00, 0xFF, 0x61};
  ASSERT_EQ(::write(pty.master, sent.data(), sent.size()), static_cast<ssize_t>(sent.size()));
  std::array<std::uint8_t, 8> got{};
  palpa::error_code read_ec;
  palpa::asio::async_read(line->stream, palpa::asio::buffer(got),
                          [&](palpa::error_code ec, std::size_t) { read_ec = ec; });
  const std::array<std::uint8_t, 3> reply{0x7A, 0x0D, 0x00};
  palpa::asio::async_write(line->stream, palpa::asio::buffer(reply),
                           [](palpa::error_code, std::size_t) {});
  io.run();
  EXPECT_FALSE(read_ec) << read_ec.message();
  EXPECT_EQ(got, sent);
  std::array<std::uint8_t, 3> back{};
  ASSERT_EQ(::read(pty.master, back.data(), back.size()), 3);
  EXPECT_EQ(back, reply);
}

TEST(TactileSerialLine, FlushDiscardsUnreadInput) {
  Pty pty;
  palpa::asio::io_context io;
  auto line = palpa::transport::open_serial_line(io, {pty.name, 1'000'000, 1, false});
  ASSERT_TRUE(line.ok());
  const std::uint8_t junk[4] = {1, 2, 3, 4};
  ASSERT_EQ(::write(pty.master, junk, 4), 4);
  ::tcdrain(pty.master);
  ASSERT_TRUE(palpa::transport::flush_serial(line->stream).ok());
  int pending = -1;
  ASSERT_EQ(::ioctl(line->stream.native_handle(), FIONREAD, &pending), 0);
  EXPECT_EQ(pending, 0);
}

TEST(TactileSerialLine, ErrorsNameTheDevice) {
  palpa::asio::io_context io;
  auto missing =
      palpa::transport::open_serial_line(io, {"/dev/palpa-no-such-tty", 1'000'000, 1, true});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "/dev/palpa-no-such-tty: open: No such file or directory");

  auto not_tty = palpa::transport::open_serial_line(io, {"/dev/null", 1'000'000, 1, true});
  ASSERT_FALSE(not_tty.ok());
  EXPECT_EQ(not_tty.error().message, "/dev/null: not a terminal device");

  Pty pty;
  auto bad_stop = palpa::transport::open_serial_line(io, {pty.name, 1'000'000, 3, true});
  ASSERT_FALSE(bad_stop.ok());
  EXPECT_EQ(bad_stop.error().message, pty.name + ": stop bits must be 1 or 2, got 3");
  auto bad_baud = palpa::transport::open_serial_line(io, {pty.name, 0, 1, true});
  ASSERT_FALSE(bad_baud.ok());
  EXPECT_EQ(bad_baud.error().message, pty.name + ": baud rate must be positive");
  auto empty = palpa::transport::open_serial_line(io, {"", 1'000'000, 1, true});
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().message, "serial line: no device given");
}

}  // namespace
