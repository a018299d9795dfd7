// The kernel's arrival time of a datagram, for the FRI emulator's quality rating and bench_fri's
// round trips: both must judge the peer, not how late their own thread got round to reading.
//
// With SO_TIMESTAMPNS on, recvmsg hands over an SCM_TIMESTAMPNS control message: a timespec on
// CLOCK_REALTIME. The round trips are on the steady clock, so the stamp is moved there by its age:
// arrival = now − (realtime now − stamp), with `now` the steady time read just after recvmsg.
// receive_stamped() is that read; kernel_arrival() the conversion, apart so that it can be tested.
#pragma once

#include <sys/socket.h>
#include <time.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>

namespace palpa::sim::fri {

// Room for the one control message SO_TIMESTAMPNS adds; the buffer must be aligned as cmsghdr.
inline constexpr std::size_t kTimestampControlSize = CMSG_SPACE(sizeof(timespec));

// The arrival time of the datagram `msg` was filled with: `now` less the age of its kernel stamp.
// `now` itself when there is no stamp (SO_TIMESTAMPNS off, control buffer too small) or the stamp
// lies ahead of the realtime clock (it was stepped back): then reading time is the best there is.
inline std::chrono::steady_clock::time_point kernel_arrival(
    const msghdr& msg, std::chrono::steady_clock::time_point now) noexcept {
  // CMSG_FIRSTHDR/CMSG_NXTHDR take a non-const msghdr but only read it.
  auto& m = const_cast<msghdr&>(msg);
  for (cmsghdr* c = CMSG_FIRSTHDR(&m); c != nullptr; c = CMSG_NXTHDR(&m, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMPNS ||
        c->cmsg_len < CMSG_LEN(sizeof(timespec))) {
      continue;
    }
    timespec stamp{};
    std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
    timespec real{};
    ::clock_gettime(CLOCK_REALTIME, &real);
    const auto ago = std::chrono::seconds(real.tv_sec - stamp.tv_sec) +
                     std::chrono::nanoseconds(real.tv_nsec - stamp.tv_nsec);
    if (ago.count() < 0) {
      {
        { return now; }
      }
    }
    return now - std::chrono::duration_cast<std::chrono::steady_clock::duration>(ago);
  }
  return now;
}

struct StampedDatagram {
  std::size_t size = 0;
  std::chrono::steady_clock::time_point arrival;
  socklen_t sender_size = 0;  // bytes of the sender's address written (when one was asked for)
};

// Reads one datagram from `fd` (SO_TIMESTAMPNS on) into `buffer` with recvmsg(`flags`), and the
// sender's address into `sender` when given. Nothing on an error (EAGAIN under MSG_DONTWAIT).
inline std::optional<StampedDatagram> receive_stamped(int fd, std::span<std::uint8_t> buffer,
                                                      int flags = 0,
                                                      sockaddr_storage* sender = nullptr) noexcept {
  iovec iov{buffer.data(), buffer.size()};
  alignas(cmsghdr) char control[kTimestampControlSize];
  msghdr msg{};
  if (sender != nullptr) {
    msg.msg_name = sender;
    msg.msg_namelen = sizeof *sender;
  }
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd, &msg, flags);
  if (n < 0) {
    {
      { return std::nullopt; }
    }
  }
  return StampedDatagram{static_cast<std::size_t>(n),
                         kernel_arrival(msg, std::chrono::steady_clock::now()), msg.msg_namelen};
}

}  // namespace palpa::sim::fri
