// mlockall(MCL_CURRENT | MCL_FUTURE) for the processes that answer a real-time peer (palpad's FRI
// cycle, palpa-sim's emulators): a page of them paged out — code not run for a while, which a
// kernel's proactive reclaim (DAMON "pageout" schemes on this kind of machine) writes back — costs
// a disk read when it is next touched, and a cycle that waits for it is late.
//
// Not under AddressSanitizer: its shadow memory is terabytes of reserved address space, which
// MCL_CURRENT would try to make resident.
#pragma once

#include <sys/mman.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "palpa/errno_text.hpp"
#include "palpa/sanitizer.hpp"

namespace palpa {

// The soft limit of `resource` as text ("unlimited" or bytes / a count).
inline std::string rlimit_text(int resource) {
  rlimit rl{};
  if (getrlimit(resource, &rl) != 0) {
    return "unknown";
  }
  return rl.rlim_cur == RLIM_INFINITY ? std::string("unlimited") : std::to_string(rl.rlim_cur);
}

// Empty when all memory is locked, otherwise why it is not.
inline std::string lock_all_memory() {
  if constexpr (kAddressSanitizer) {
    return "not under AddressSanitizer (its shadow memory cannot be locked)";
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    return {};
  }
  const int e = errno;
  return std::string("mlockall refused: ") + palpa::errno_text(e) + " (RLIMIT_MEMLOCK is " +
         rlimit_text(RLIMIT_MEMLOCK) + " bytes; needs CAP_IPC_LOCK or a large enough limit)";
}

}  // namespace palpa
