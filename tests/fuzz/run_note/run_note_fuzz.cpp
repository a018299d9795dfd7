// libFuzzer target: what a replay reads back from a capture's comments (daemon/cell/run_note.hpp):
// the run note (a packet's comment) and the recorded result (an interface statistics block's). The
// input is the comments, NUL-separated, each led by a flag byte ('s': a statistics block's). Any
// comments give a note or an error that says why, never a crash or an exception; a recorded result
// that is found compares equal to itself.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "daemon/cell/run_note.hpp"

using namespace palpa::daemon;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  std::vector<palpa::capture::Capture::Comment> comments;
  std::size_t start = 0;
  while (start < input.size()) {
    std::size_t end = input.find('\0', start);
    if (end == std::string_view::npos) {
      end = input.size();
    }
    const std::string_view chunk = input.substr(start, end - start);
    if (!chunk.empty()) {
      comments.push_back({comments.size() + 1, std::string(chunk.substr(1)), chunk[0] == 's'});
    }
    start = end + 1;
  }
  if (auto note = find_run_note(comments); !note && note.error().message.empty()) {
    std::abort();
  }
  auto recorded = find_recorded_result(comments);
  if (!recorded) {
    if (recorded.error().message.empty()) {
      std::abort();
    }
  } else if (*recorded) {
    if (compare_recorded_result(**recorded, **recorded)) {
      std::abort();
    }
  }
  return 0;
}
