// palpad's run note: what `palpad --replay` needs to start the same run on a capture, written by
// the service as the pcapng comment of the capture's first packet (docs/capture.md, "The run
// note"): the explore request, the service's run clock and FRI quality bookkeeping, and the FRI
// session's counters at the first recorded cycle.
//   {"palpa_run": 1, "label": "denkmit_m", "phases": ["contact", ...], "clock": 12.345,
//    "quality_low_since": null,
//    "fri": {"sequence": 2468, "send_counter": 0, "state": 4, "reference": [7 joints]}}
// "phases" empty: the configured ones. Doubles are written with 17 significant digits, so the
// replay starts from the same bits.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "daemon/explorer/explorer.hpp"
#include "drivers/fri/client_session.hpp"
#include "drivers/transport/capture_reader.hpp"
#include "palpa/result.hpp"

namespace palpa::daemon {

struct RunNote {
  explorer::ExploreRequest request;
  double clock = 0.0;                      // s, the service's run clock before the first cycle
  std::optional<double> quality_low_since;  // run clock since the FRI quality is below the minimum
  fri::ClientSession::ResumePoint fri;
};

std::string to_comment(const RunNote& note);
// The note in a capture's comments; an error when there is none or it does not parse (naming the
// packet).
Result<RunNote> find_run_note(const std::vector<capture::Capture::Comment>& comments);

}  // namespace palpa::daemon
