#include "daemon/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstring>

#include "palpa/errno_text.hpp"
#include "palpa/memory_lock.hpp"

namespace palpa::daemon {
namespace {

nlohmann::json outcome_json(const RealtimeOutcome& o) {
  return {{"requested", o.requested}, {"ok", o.ok}, {"message", o.message}};
}

}  // namespace

nlohmann::json RealtimeReport::to_json() const {
  return {{"sched_fifo", outcome_json(scheduling)}, {"mlockall", outcome_json(memory_lock)}};
}

RealtimeReport apply_realtime(const RealtimeConfig& config) {
  RealtimeReport r;
  if (config.priority > 0) {
    r.scheduling.requested = true;
    sched_param param{};
    param.sched_priority = config.priority;
    if (sched_setscheduler(0, SCHED_FIFO, &param) == 0) {
      r.scheduling.ok = true;
      r.scheduling.message = "SCHED_FIFO priority " + std::to_string(config.priority);
    } else {
      const int e = errno;
      r.scheduling.message =
          "SCHED_FIFO priority " + std::to_string(config.priority) +
          " refused: " + palpa::errno_text(e) +
          " (needs CAP_SYS_NICE or RLIMIT_RTPRIO >= " + std::to_string(config.priority) +
          ", which is " + rlimit_text(RLIMIT_RTPRIO) + "; under systemd: LimitRTPRIO=)";
    }
  } else {
    r.scheduling.message = "off (realtime.priority)";
  }
  if (config.mlockall) {
    r.memory_lock.requested = true;
    const std::string refused = lock_all_memory();
    if (refused.empty()) {
      r.memory_lock.ok = true;
      r.memory_lock.message = "all memory locked";
    } else {
      r.memory_lock.message = refused + (kAddressSanitizer ? "" : "; under systemd: LimitMEMLOCK=");
    }
  } else {
    r.memory_lock.message = "off (realtime.mlockall)";
  }
  return r;
}

}  // namespace palpa::daemon
