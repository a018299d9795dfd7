// A device link's congestion control is set to one that does not pace (tcp_congestion.hpp), and a
// refusal is reported with the algorithm's name rather than ignored silently by the call itself.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <string>

#include "drivers/transport/tcp_congestion.hpp"

namespace palpa::transport {
namespace {

std::string congestion_control(int fd) {
  std::array<char, 32> name{};
  socklen_t size = name.size();
  if (::getsockopt(fd, IPPROTO_TCP, TCP_CONGESTION, name.data(), &size) != 0) {
    return "getsockopt failed";
  }
  return std::string(name.data());
}

TEST(TcpCongestion, ADeviceSocketUsesCubic) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  const Status s = use_device_congestion_control(fd);
  if (!s) {
    ::close(fd);
    GTEST_SKIP() << "this kernel refuses it: " << s.error().message;
  }
  EXPECT_EQ(congestion_control(fd), kDeviceCongestionControl);
  ::close(fd);
}

TEST(TcpCongestion, ARefusalNamesTheAlgorithm) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);  // not TCP: the kernel refuses the option
  ASSERT_GE(fd, 0);
  const Status s = use_device_congestion_control(fd);
  ::close(fd);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("cubic"), std::string::npos) << s.error().message;
}

}  // namespace
}  // namespace palpa::transport
