// palpad's run note: what `palpad --replay` needs to start the same run on a capture, written by
// the run controller (through its capture rotation) as the pcapng comment of the capture's first
// packet (docs/capture.md, "The run note"): the explore request, the cycle bridge's run clock and
// FRI quality bookkeeping, and the FRI session's counters at the first recorded cycle.
//   {"palpa_run": 1, "label": "denkmit_m", "phases": ["contact", ...], "clock": 12.345,
//    "quality_low_since": null,
//    "fri": {"sequence": 2468, "send_counter": 0, "state": 4, "reference": [7 joints]},
//    "pad": {"pad": {...}, "calibration": {...}, ...}}   (since issue 17; absent before)
// "phases" empty: the configured ones. Doubles are written with 17 significant digits, so the
// replay starts from the same bits.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "capture/reader.hpp"
#include "daemon/explorer/explorer.hpp"
#include "drivers/fri/client_session.hpp"
#include "palpa/result.hpp"

namespace palpa::daemon {

struct RunNote {
  explorer::ExploreRequest request;
  double clock = 0.0;  // s, the cycle bridge's run clock before the first cycle
  std::optional<double> quality_low_since;  // run clock since the FRI quality is below the minimum
  fri::ClientSession::ResumePoint fri;
  // The pad the run estimates with, as JSON text (daemon/exploration/pad_calibration.hpp,
  // to_note_json); empty: a note written before palpad kept pad calibrations.
  std::string pad;
};

std::string to_comment(const RunNote& note);
// The note in a capture's comments; an error when there is none or it does not parse (naming the
// packet).
Result<RunNote> find_run_note(const std::vector<capture::Capture::Comment>& comments);

// The recorded result (docs/capture.md, "The recorded result"): what `explore --json` printed of
// the run that a replay must reproduce — status, reason, label and every member of the estimate
// (mass, com, pad, stiffness, friction, condition_number, method, warnings; not its "trace" name) —
// as {"palpa_result": 1, ...}.
nlohmann::json recorded_result(const std::string& status, const std::optional<std::string>& reason,
                               const std::optional<std::string>& label,
                               const nlohmann::json& estimate);
// Appends it to a closed capture as the opt_comment of an interface statistics block (pcapng's
// block for what is known at the end of a capture; Wireshark and tshark read past it).
// The block takes at most capture::pcapng::kStatisticsBlockMaxBytes: the recorder is given
// store.capture_max_bytes less that, so the capture with its result stays within the bound.
Status append_recorded_result(const std::filesystem::path& capture, const nlohmann::json& result);
// The recorded result among a loaded capture's comments (an interface statistics block's; the last
// one); nullopt when it holds none (recorded before palpad wrote one, or by someone else). An error
// for a recorded result of another version.
Result<std::optional<nlohmann::json>> find_recorded_result(
    const std::vector<capture::Capture::Comment>& comments);

// The first field of a recorded result that a replay's result (`explore --json`'s object) does not
// reproduce: its name ("mass.value", "com.std[2]"), the recorded and the replayed value as JSON
// ("missing" when the replay has no such field).
struct ResultDifference {
  std::string field;
  std::string recorded;
  std::string replayed;
  std::string describe() const {
    return field + ": recorded " + recorded + ", replayed " + replayed;
  }
};
std::optional<ResultDifference> compare_recorded_result(const nlohmann::json& recorded,
                                                        const nlohmann::json& replayed);

}  // namespace palpa::daemon
