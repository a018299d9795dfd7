// palpactl ack-fault [--release]: acknowledges a stop of the FRI command guard (commands are taken
// again, issue 16) and the WSG 50's FAST STOP or fault so that it moves again (after palpad was
// killed, the gripper's TCP link dropped without the disconnect announcement and the gripper
// stopped itself); palpad then homes it, which opens the fingers. With a grip force measured palpad
// refuses unless --release says the object is supported.
#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "tools/palpactl/command.hpp"
#include "tools/palpactl/daemon_call.hpp"
#include "tools/palpactl/json_field.hpp"

namespace palpactl {
namespace {

using nlohmann::json;

std::function<int()> setup_ack_fault(CLI::App& app, const GlobalOptions& global) {
  app.description(
      "acknowledge a stop of the FRI command guard, and the gripper's FAST STOP or fault (palpad "
      "then homes it: the fingers open)");
  auto release = std::make_shared<bool>(false);
  app.add_flag("--release", *release,
               "the gripper may open although it measures a grip force: the object is supported");
  return [&global, release]() -> int {
    // Homing the WSG 50 over its whole stroke takes seconds.
    const DaemonCall call{.method = "ack_fault",
                          .params = json{{"release", *release}},
                          .timeout = std::chrono::seconds(60),
                          .what = "ack-fault"};
    return call_palpad(global, call, json_or(global, [](std::ostream& out, const json& result) {
                         const char* what = result.contains("guard") ? "fri" : "gripper";
                         out << what << ": " << string_or(result, "message", "done") << "\n";
                       }));
  };
}

}  // namespace
}  // namespace palpactl

PALPACTL_COMMAND("ack-fault", palpactl::setup_ack_fault);
