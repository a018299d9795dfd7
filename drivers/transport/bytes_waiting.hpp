// How many bytes have arrived on a descriptor that no read has taken yet (FIONREAD: a socket's
// receive queue, a tty's input queue), without waiting. The FRI cycle has the device bytes that
// came ahead of its datagram read first (fri::ClientSession::ReadFirst, docs/fri.md "Client
// cycle"): this is how a link tells that some are still waiting.
#pragma once

#include <sys/ioctl.h>

#include <cstddef>

namespace palpa::transport {

// 0 for a closed descriptor (-1) or one that cannot tell.
inline std::size_t bytes_waiting_on(int fd) noexcept {
  int n = 0;
  if (fd < 0 || ::ioctl(fd, FIONREAD, &n) != 0 || n < 0) {
    return 0;
  }
  return static_cast<std::size_t>(n);
}

}  // namespace palpa::transport
