// The three endpoint layouts of controller_endpoints.hpp. A drawn client port is held by a socket
// of this process until the controller is bound, so nothing else takes it meanwhile; the client
// (palpad) binds it later.
#include "tools/sim/fri/controller_endpoints.hpp"

#include <unistd.h>

#include <utility>

namespace palpa::sim::fri {
namespace {

constexpr const char* kLoopbackClient = "127.0.0.1";
constexpr const char* kLoopbackController = "127.0.0.2";

// A socket holding `port` (0: one the OS draws) on `address`.
Result<asio::ip::udp::socket> reserve_port(asio::io_context& io,
                                           const asio::ip::address_v4& address,
                                           std::uint16_t port) {
  asio::ip::udp::socket s(io);
  error_code ec;
  s.open(asio::ip::udp::v4(), ec);
  if (!ec) {
    s.bind({address, port}, ec);
  }
  if (ec) {
    return fail("cannot bind UDP " + address.to_string() + ":" + std::to_string(port) + ": " +
                ec.message());
  }
  return s;
}

Result<StartedController> start_loopback(asio::io_context& io, EmulatorConfig config,
                                         std::uint16_t client_port) {
  const auto client_ip = asio::ip::make_address_v4(kLoopbackClient);
  const auto controller_ip = asio::ip::make_address_v4(kLoopbackController);
  if (auto probe = reserve_port(io, controller_ip, 0); !probe) {
    return fail(
        "cannot bind the FRI controller's address " + std::string(kLoopbackController) + ": " +
        probe.error().message +
        " (palpa-sim's controller sends from a second loopback address with the client's port "
        "number, protocols.md §5; on Linux all of 127.0.0.0/8 is loopback, elsewhere add the "
        "alias, e.g. `ifconfig lo0 alias 127.0.0.2`)");
  }
  // A drawn P already taken on 127.0.0.2 (another simulator's controller) is given back and
  // another one drawn; a P the user chose gets one attempt.
  std::string last_error = "no attempt";
  const int attempts = client_port == 0 ? 64 : 1;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    auto reserve = reserve_port(io, client_ip, client_port);
    if (!reserve) {
      return fail(reserve.error().message);
    }
    const std::uint16_t port = reserve->local_endpoint().port();
    config.bind = {controller_ip, port};
    config.client = {client_ip, port};
    auto emulator = std::make_unique<ControllerEmulator>(io, config);
    try {
      emulator->start();
    } catch (const boost::system::system_error& e) {
      last_error = std::string(kLoopbackController) + ":" + std::to_string(port) + ": " + e.what();
      continue;
    }
    StartedController s;
    s.mode = FriEndpointMode::kLoopback;
    s.emulator = std::move(emulator);
    s.controller = config.bind;
    s.client = config.client;
    s.client_bind = kLoopbackClient;
    return s;  // `reserve` closes here: P on 127.0.0.1 is the client's
  }
  return fail("FRI controller: no UDP port free on both loopback addresses (last: " + last_error +
              ")");
}

// The client's P held on every address, as a client that binds INADDR_ANY:P needs it.
Result<StartedController> start_reply(asio::io_context& io, EmulatorConfig config,
                                      std::uint16_t client_port) {
  auto reserve = reserve_port(io, asio::ip::address_v4::any(), client_port);
  if (!reserve) {
    return fail(reserve.error().message);
  }
  const std::uint16_t port = reserve->local_endpoint().port();
  const auto loopback = asio::ip::make_address_v4(kLoopbackClient);
  config.bind = {loopback, 0};  // Q: drawn while P is held, so Q ≠ P
  config.client = {loopback, port};
  auto emulator = std::make_unique<ControllerEmulator>(io, config);
  try {
    emulator->start();
  } catch (const boost::system::system_error& e) {
    return fail("FRI controller on " + loopback.to_string() + ": " + e.what());
  }
  StartedController s;
  s.mode = FriEndpointMode::kReply;
  s.controller = emulator->local_endpoint();
  s.emulator = std::move(emulator);
  s.client = config.client;
  s.client_bind = "0.0.0.0";
  return s;
}

Result<StartedController> start_netns(asio::io_context& io, EmulatorConfig config,
                                      std::uint16_t client_port) {
  auto reserve = reserve_port(io, asio::ip::address_v4::any(), client_port);
  if (!reserve) {
    return fail(reserve.error().message);
  }
  const std::uint16_t port = reserve->local_endpoint().port();
  auto created = NetworkNamespace::create();
  if (!created) {
    return fail(created.error().message);
  }
  auto netns = std::move(*created);
  auto fd = netns->open_udp_socket();
  if (!fd) {
    return fail(fd.error().message);
  }
  config.socket_fd = *fd;
  config.bind = {netns->inside_address(), port};
  config.client = {netns->host_address(), port};
  auto emulator = std::make_unique<ControllerEmulator>(io, config);
  try {
    emulator->start();
  } catch (const boost::system::system_error& e) {
    return fail("FRI controller on " + config.bind.address().to_string() + ":" +
                std::to_string(port) + " in " + netns->name() + ": " + e.what());
  }
  StartedController s;
  s.mode = FriEndpointMode::kNetns;
  s.netns = std::move(netns);
  s.emulator = std::move(emulator);
  s.controller = config.bind;
  s.client = config.client;
  s.client_bind = "0.0.0.0";
  return s;
}

}  // namespace

std::optional<FriEndpointMode> parse_fri_endpoint(std::string_view name) noexcept {
  if (name == "loopback") {
    return FriEndpointMode::kLoopback;
  }
  if (name == "reply") {
    return FriEndpointMode::kReply;
  }
  if (name == "netns") {
    return FriEndpointMode::kNetns;
  }
  return std::nullopt;
}

const char* to_string(FriEndpointMode mode) noexcept {
  switch (mode) {
    case FriEndpointMode::kLoopback:
      return "loopback";
    case FriEndpointMode::kReply:
      return "reply";
    case FriEndpointMode::kNetns:
      return "netns";
  }
  return "?";
}

Result<StartedController> start_controller(asio::io_context& io, EmulatorConfig config,
                                           FriEndpointMode mode, std::uint16_t client_port) {
  switch (mode) {
    case FriEndpointMode::kLoopback:
      return start_loopback(io, std::move(config), client_port);
    case FriEndpointMode::kReply:
      return start_reply(io, std::move(config), client_port);
    case FriEndpointMode::kNetns:
      return start_netns(io, std::move(config), client_port);
  }
  return fail("unknown FRI endpoint mode");
}

}  // namespace palpa::sim::fri
