// Where palpa-sim's FRI controller sends from and where its client is (palpa-sim --fri-endpoint,
// docs/sim.md "Your own FRI client against palpa-sim"). The real controller sends from its own
// address with the client's port number P (protocols.md §3.1, §5); on one machine that takes a
// second address:
// - loopback: the controller on 127.0.0.2:P, the client on 127.0.0.1:P (palpad's default here).
// - reply: the controller on 127.0.0.1:Q, Q ≠ P, to a client on P that answers whoever sent the
//   message (the KUKA SDK started without a controller address, recvfrom/sendto).
// - netns: the controller on P in a network namespace of its own behind a veth pair
//   (network_namespace.hpp), so a client may bind INADDR_ANY:P and connect() to controller:P, as
//   the SDK started with a controller address does. Root only.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "palpa/asio.hpp"
#include "palpa/result.hpp"
#include "tools/sim/fri/controller_emulator.hpp"
#include "tools/sim/fri/network_namespace.hpp"

namespace palpa::sim::fri {

enum class FriEndpointMode { kLoopback, kReply, kNetns };
inline constexpr const char* kFriEndpointNames = "loopback, reply, netns";
std::optional<FriEndpointMode> parse_fri_endpoint(std::string_view name) noexcept;
const char* to_string(FriEndpointMode mode) noexcept;

struct StartedController {
  FriEndpointMode mode = FriEndpointMode::kLoopback;
  std::unique_ptr<NetworkNamespace> netns;  // netns only; outlives the emulator's socket
  std::unique_ptr<ControllerEmulator> emulator;
  asio::ip::udp::endpoint controller;  // where monitoring messages come from
  asio::ip::udp::endpoint client;      // where they go: the client's address and port P
  std::string client_bind;             // the address a client binds P on ("0.0.0.0": any)
};

// Starts the controller (EmulatorConfig::bind and ::client are set here). `client_port` 0: a port
// free for the client is drawn; otherwise that port, which must be free.
Result<StartedController> start_controller(asio::io_context& io, EmulatorConfig config,
                                           FriEndpointMode mode, std::uint16_t client_port);

}  // namespace palpa::sim::fri
