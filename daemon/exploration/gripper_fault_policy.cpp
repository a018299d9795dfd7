// The FAST STOP acknowledge/release policy (gripper_fault_policy.hpp).
#include "daemon/exploration/gripper_fault_policy.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <string>

namespace palpa::daemon {

using nlohmann::json;

void acknowledge_gripper_fault(App& app, Cell& cell, bool run_busy, bool release,
                               const CallContext& ctx, const Responder& respond) {
  if (run_busy) {
    respond(fail(
        operation_failed("ack_fault: an exploration is running; palpactl abort stops it first")));
    return;
  }
  const wsg50::GripperState& g = cell.gripper().state();
  if (g.connection != wsg50::ConnectionState::kConnected) {
    respond(fail(operation_failed("ack_fault: the gripper is not connected (" +
                                  cell.gripper_status().value("state", std::string("?")) + ")")));
    return;
  }
  if (!g.fast_stop && cell.gripper_ready()) {
    respond(json{{"acknowledged", false},
                 {"homed", true},
                 {"message", "the gripper has no FAST STOP or fault to acknowledge"}});
    return;
  }
  const double force = g.force.sequence > 0 ? std::abs(g.force.value) : 0.0;
  if (force > kHeldForce && !release) {
    respond(fail(operation_failed(
        "ack_fault: the gripper measures a grip force of " + fmt::format("{:.1f}", force) +
        " N: it may hold an object, and homing after the acknowledgement opens the fingers. "
        "Support "
        "or remove the object, then acknowledge with release (palpactl ack-fault --release)")));
    return;
  }
  std::string who;
  if (ctx.peer) {
    const auto c = ctx.peer->credentials();
    who = " by pid " + std::to_string(c.pid) + ", uid " + std::to_string(c.uid);
  }
  spdlog::warn("gripper: acknowledging FAST STOP / fault{} (grip force {:.1f} N{})", who, force,
               release ? ", release confirmed" : "");
  cell.acknowledge_gripper_fault([&app, &cell, respond](const Status& s) {
    if (!s) {
      respond(fail(operation_failed("ack_fault: " + s.error().message)));
      return;
    }
    app.refresh_status();
    const bool homed = cell.gripper_ready();
    respond(json{{"acknowledged", true},
                 {"homed", homed},
                 {"message", std::string("FAST STOP acknowledged; the gripper is ") +
                                 (homed ? "homed" : "homing")}});
  });
}

}  // namespace palpa::daemon
