#include "drivers/transport/tcp_congestion.hpp"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>

#include <cerrno>
#include <string>

#include "palpa/errno_text.hpp"

namespace palpa::transport {

Status use_device_congestion_control(int fd) {
  const std::string_view name = kDeviceCongestionControl;
  if (::setsockopt(fd, IPPROTO_TCP, TCP_CONGESTION, name.data(),
                   static_cast<socklen_t>(name.size())) != 0) {
    return fail("TCP congestion control " + std::string(name) + ": " + palpa::errno_text(errno));
  }
  return {};
}

}  // namespace palpa::transport
