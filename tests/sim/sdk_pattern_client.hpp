// An FRI client that makes exactly the socket calls of the KUKA FRI Client SDK's UdpConnection
// (protocols.md §3.1), and answers as the SDK's LBRClient does by default: every monitoring message
// with a command message, in COMMANDING_WAIT/ACTIVE mirroring the interpolator's joints. It is
// what the SDK's examples and lbr_fri_ros2 do on the wire, so palpa-sim's --fri-endpoint modes are
// tested against the pattern, not against palpad's own session:
// - open(P, controller): socket(); bind(INADDR_ANY:P); with a controller address, connect() to
//   controller:P and then recv()/send(); without one recvfrom() and sendto() the last sender.
#pragma once

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

#include "drivers/fri/codec.hpp"
#include "drivers/fri/messages.hpp"
#include "palpa/asio.hpp"

namespace palpa::test {

class SdkPatternClient {
 public:
  // Throws std::runtime_error naming the call that failed (bind's failure is the SDK's
  // "binding port number P failed!").
  SdkPatternClient(std::uint16_t port, std::optional<asio::ip::address_v4> controller) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd_ < 0) {
      throw std::runtime_error("socket: " + std::string(std::strerror(errno)));
    }
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_addr.s_addr = htonl(INADDR_ANY);
    local.sin_port = htons(port);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd_);
      throw std::runtime_error("binding port number " + std::to_string(port) + " failed: " + why);
    }
    if (controller) {
      sockaddr_in remote{};
      remote.sin_family = AF_INET;
      remote.sin_addr.s_addr = htonl(controller->to_uint());
      remote.sin_port = htons(port);
      if (::connect(fd_, reinterpret_cast<const sockaddr*>(&remote), sizeof remote) != 0) {
        const std::string why = std::strerror(errno);
        ::close(fd_);
        throw std::runtime_error("connect: " + why);
      }
      connected_ = true;
    }
  }
  SdkPatternClient(const SdkPatternClient&) = delete;
  SdkPatternClient& operator=(const SdkPatternClient&) = delete;
  ~SdkPatternClient() { ::close(fd_); }

  // One monitoring message received and answered; false when none came within `timeout_ms` or it
  // did not decode.
  bool step(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) {
      return false;
    }
    ssize_t n = 0;
    if (connected_) {
      n = ::recv(fd_, rx_.data(), rx_.size(), 0);
    } else {
      socklen_t len = sizeof sender_;
      n = ::recvfrom(fd_, rx_.data(), rx_.size(), 0, reinterpret_cast<sockaddr*>(&sender_), &len);
    }
    if (n <= 0) {
      return false;
    }
    fri::MonitoringMessage m;
    if (!fri::decode_monitoring(std::span(rx_.data(), static_cast<std::size_t>(n)),
                                fri::Version::k1, m)) {
      ++undecodable;
      return false;
    }
    ++received;
    if (m.connection_info) {
      state = m.connection_info->session_state;
    }
    fri::CommandMessage c;
    c.header.message_id = fri::kCommandMessageId;
    c.header.sequence = ++sequence_;
    c.header.reflected_sequence = m.header.sequence;
    if ((state == fri::SessionState::kCommandingWait ||
         state == fri::SessionState::kCommandingActive) &&
        m.ipo_joint_position) {
      c.joint_position = *m.ipo_joint_position;
    }
    if (state == fri::SessionState::kCommandingActive) {
      ++active;
    }
    const auto encoded = fri::encode_command(c, fri::Version::k1, tx_);
    if (!encoded) {
      return false;
    }
    const ssize_t sent =
        connected_ ? ::send(fd_, tx_.data(), *encoded, 0)
                   : ::sendto(fd_, tx_.data(), *encoded, 0,
                              reinterpret_cast<const sockaddr*>(&sender_), sizeof sender_);
    return sent == static_cast<ssize_t>(*encoded);
  }

  fri::SessionState state = fri::SessionState::kIdle;
  std::uint64_t received = 0;
  std::uint64_t active = 0;  // messages received in COMMANDING_ACTIVE
  std::uint64_t undecodable = 0;

 private:
  int fd_ = -1;
  bool connected_ = false;
  sockaddr_in sender_{};
  std::uint32_t sequence_ = 0;
  std::array<std::uint8_t, 1500> rx_{};
  std::array<std::uint8_t, 1500> tx_{};
};

}  // namespace palpa::test
