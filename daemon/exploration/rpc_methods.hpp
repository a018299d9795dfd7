// The exploration's socket methods, a thin facade over the run controller: each parses its
// parameters (rpc_params.hpp) and forwards. `explore`, `calibrate_pad`, `abort`, `ack_fault`,
// `subscribe`, `recognize` (the controller), and `runs`, `run`, `export` (store reads, on the
// worker). Also the status sections (`phase`, `explorer`, the devices): the `status` method's
// view of the run and the cell, read from the controller.
#pragma once

#include "daemon/app.hpp"

namespace palpa::daemon {

class RunController;

void register_exploration_methods(App& app, RunController& runs);

}  // namespace palpa::daemon
