// The FAST STOP policy of `ack_fault`. A WSG 50 in FAST STOP (a TCP drop without the disconnect
// announcement, e.g. palpad killed, puts it there, protocols.md §1.11) refuses every motion,
// homing too, until it is acknowledged. After the acknowledgement the cell homes it, which opens
// the fingers: with a grip force measured, an object may be held and would fall, so the operator
// must say that it is supported (release).
#pragma once

#include "daemon/app.hpp"
#include "daemon/cell/cell.hpp"
#include "daemon/json_rpc.hpp"

namespace palpa::daemon {

// N: above this grip force the gripper may hold an object (the open fingers measure < 0.1 N).
inline constexpr double kHeldForce = 1.0;

// Acknowledges the gripper's FAST STOP or fault unless a run is going on (`run_busy`), the gripper
// is not connected, or it may hold an object and `release` was not given; answers `respond`.
void acknowledge_gripper_fault(App& app, Cell& cell, bool run_busy, bool release,
                               const CallContext& ctx, const Responder& respond);

}  // namespace palpa::daemon
