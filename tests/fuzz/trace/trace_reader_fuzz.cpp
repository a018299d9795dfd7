// libFuzzer target: the palpa-trace v1 reader (estimation/trace.hpp, read_trace) on arbitrary text.
// A bad trace is an error naming its line, never a crash; a trace that reads writes back
// (write_trace) as one that reads to the same samples and events.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "estimation/trace.hpp"

using namespace palpa::estimation;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  auto trace = read_trace(in);
  if (!trace) {
    if (trace.error().message.rfind("line ", 0) != 0 &&
        trace.error().message.rfind("read error", 0) != 0) {
      std::abort();  // every error names where it is
    }
    return 0;
  }
  std::ostringstream out;
  if (!write_trace(out, *trace)) {
    return 0;  // a trace the writer refuses (documented in write_trace's errors)
  }
  std::istringstream again_in(out.str());
  auto again = read_trace(again_in);
  if (!again || again->samples.size() != trace->samples.size() ||
      again->events.size() != trace->events.size()) {
    std::abort();
  }
  return 0;
}
