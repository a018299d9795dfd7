// A network namespace of palpa-sim's own behind a veth pair, for --fri-endpoint netns: the FRI
// controller lives at 10.213.N.2 inside it and the client's side of the pair is 10.213.N.1, so that
// a client written on the KUKA FRI Client SDK's socket pattern — bind INADDR_ANY:P, connect() to
// controller:P (protocols.md §3.1) — works unchanged against the simulator, which on one loopback
// it cannot (its bind of INADDR_ANY:P collides with the controller's P). Needs root (CAP_NET_ADMIN)
// and iproute2's `ip`; made at start, deleted at exit, a leftover of a killed palpa-sim is
// deleted by the next one.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "palpa/asio.hpp"
#include "palpa/result.hpp"

namespace palpa::sim::fri {

class NetworkNamespace {
 public:
  // Creates the namespace `palpa-sim-<pid>` and its veth pair, both ends up.
  static Result<std::unique_ptr<NetworkNamespace>> create();
  NetworkNamespace(const NetworkNamespace&) = delete;
  NetworkNamespace& operator=(const NetworkNamespace&) = delete;
  ~NetworkNamespace();  // deletes the namespace (and with it both ends of the pair)

  const std::string& name() const noexcept { return name_; }
  const std::string& host_interface() const noexcept { return host_interface_; }
  asio::ip::address_v4 host_address() const noexcept { return host_; }      // the client's side
  asio::ip::address_v4 inside_address() const noexcept { return inside_; }  // the controller's

  // An IPv4 UDP socket created inside the namespace (a socket stays in the namespace it was made
  // in); the caller owns the descriptor.
  Result<int> open_udp_socket() const;

 private:
  NetworkNamespace(std::string name, std::string host_interface, const asio::ip::address_v4& host,
                   const asio::ip::address_v4& inside)
      : name_(std::move(name)),
        host_interface_(std::move(host_interface)),
        host_(host),
        inside_(inside) {}

  std::string name_;
  std::string host_interface_;
  asio::ip::address_v4 host_;
  asio::ip::address_v4 inside_;
};

}  // namespace palpa::sim::fri
