// Forwarding include: leave_realtime() moved to common/palpa/leave_realtime.hpp (issue 15). Kept
// for daemon/store/store.cpp and daemon/capture/recorder.cpp until they adopt palpa/worker_thread.hpp;
// delete this file then.
#pragma once

#include "palpa/leave_realtime.hpp"

namespace palpa::daemon {

using palpa::leave_realtime;

}  // namespace palpa::daemon
