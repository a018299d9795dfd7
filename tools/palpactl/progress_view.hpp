// How `palpactl explore` shows a run while it goes: the phase events as lines, and one progress
// line for the phase in progress — rewritten in place on a terminal, a new line only when it
// changes in a pipe. palpad's progress notifications are snapshots taken when they are sent, and
// some are sent late (the first phase's, held until the run has its id; the one after a phase's
// interim estimate; the last, after the run ended): a progress line is shown only for the phase
// between its phase_start and its phase_end, so the lines come in phase order and nothing follows
// the end (issue 20, item 4).
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <iosfwd>
#include <string>

namespace palpactl {

class ProgressView {
 public:
  using Clock = std::chrono::steady_clock;

  ProgressView(std::ostream& out, bool tty) : out_(out), tty_(tty) {}

  // One notification of palpad's subscribe (interfaces.md): "phase", "progress" or "waiting"
  // (before the run: what palpad waits for); others are ignored. `now` is when it arrived (the
  // phase's elapsed time is counted from its phase_start).
  void show(const std::string& method, const nlohmann::json& params, Clock::time_point now);
  // Ends a progress line left open on a terminal (before the result is printed).
  void end_line();

 private:
  std::ostream& out_;
  bool tty_;
  bool open_ = false;        // a progress line without its line end (terminal only)
  std::string phase_;        // the phase started and not yet ended; empty between phases
  Clock::time_point start_;  // when phase_ started
  std::string last_;         // the progress text last shown
};

}  // namespace palpactl
