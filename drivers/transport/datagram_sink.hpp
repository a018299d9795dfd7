// Where a datagram session sends its answers instead of a socket during a replay: the FRI client
// session's seam (drivers/fri/client_session.hpp, set_datagram_sink) and the replay source that
// compares the answers with a capture (capture/replay_session.hpp).
#pragma once

#include <cstdint>
#include <span>

namespace palpa::transport {

class DatagramSink {
 public:
  virtual ~DatagramSink() = default;
  // One datagram as the session would have sent it; valid only during the call. Called on the cycle
  // path: must not block or throw.
  virtual void send_datagram(std::span<const std::uint8_t> datagram) noexcept = 0;

 protected:
  DatagramSink() = default;
  DatagramSink(const DatagramSink&) = default;
  DatagramSink& operator=(const DatagramSink&) = default;
};

}  // namespace palpa::transport
