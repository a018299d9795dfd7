// palpactl ack-fault [--release]: acknowledges the WSG 50's FAST STOP or fault so that it moves
// again (after palpad was killed, the gripper's TCP link dropped without the disconnect
// announcement and the gripper stopped itself); palpad then homes it, which opens the fingers.
// With a grip force measured palpad refuses unless --release says the object is supported.
#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "tools/palpactl/command.hpp"
#include "tools/palpactl/json_field.hpp"
#include "tools/palpactl/rpc_client.hpp"

namespace palpactl {
namespace {

using nlohmann::json;

std::function<int()> setup_ack_fault(CLI::App& app, const GlobalOptions& global) {
  app.description(
      "acknowledge the gripper's FAST STOP or fault; palpad then homes it (the fingers open)");
  auto release = std::make_shared<bool>(false);
  app.add_flag("--release", *release,
               "the gripper may open although it measures a grip force: the object is supported");
  return [&global, release]() -> int {
    auto client = RpcClient::connect(global.socket);
    if (!client) {
      std::cerr << "palpactl: " << client.error().message << "\n";
      return exit_code_for(client.error());
    }
    // Homing the WSG 50 over its whole stroke takes seconds.
    auto result = client->call("ack_fault", json{{"release", *release}}, std::chrono::seconds(60));
    if (!result) {
      std::cerr << "palpactl: ack-fault: " << result.error().message << "\n";
      return exit_code_for(result.error());
    }
    if (global.json) {
      std::cout << result->dump() << "\n";
    } else {
      std::cout << "gripper: " << string_or(*result, "message", "done") << "\n";
    }
    return kOk;
  };
}

}  // namespace
}  // namespace palpactl

PALPACTL_COMMAND("ack-fault", palpactl::setup_ack_fault);
