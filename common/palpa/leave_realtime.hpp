// A worker thread of palpad (estimation, store writer, capture writer) starts with
// leave_realtime(): a thread inherits its creator's scheduling, so with realtime.priority it would
// run at SCHED_FIFO, and CPU work at that priority holds the event loop off a core — on two cores
// the estimate at a phase end kept the FRI answers late until the controller ended commanding.
// Header-only so that every layer's sources also build on their own (their tests).
#pragma once

#include <pthread.h>
#include <sched.h>

namespace palpa {

// Puts the calling thread back to SCHED_OTHER; a no-op in a process that is not real-time.
inline void leave_realtime() noexcept {
  sched_param param{};
  param.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
}

}  // namespace palpa
