// palpa-trace v1 (trace-v1.md): data types, a strict reader and a writer. JSON Lines on streams.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "estimation/estimate.hpp"
#include "palpa/phase.hpp"
#include "palpa/result.hpp"

namespace palpa::estimation {

using palpa::kAllPhases;  // the phases and their names: common/palpa/phase.hpp
using palpa::Phase;
using palpa::phase_from_name;
inline const char* to_string(Phase phase) {
  return palpa::phase_name(phase);
}

using Wrench = Eigen::Matrix<double, 6, 1>;  // [Fx, Fy, Fz, Mx, My, Mz], N and N·m

struct TraceHeader {
  int version = 1;
  double d_offset = 0.0;  // m: d_f = width + d_offset
  std::optional<std::string> label;
  std::optional<Eigen::Matrix3d> rotation_flange_grasp;  // tool.R_f_g
  std::optional<PadEstimate> pad;                        // model, k, n (std null)
  std::optional<std::string> created;
  std::optional<std::string> source;
};

struct Sample {
  double t = 0.0;
  Phase phase = Phase::kContact;
  int step = 0;
  std::optional<Eigen::Matrix3d> rotation;  // R: base→grasp
  std::optional<Eigen::Matrix<double, 7, 1>> q;
  double width = 0.0;
  std::optional<double> grip;
  Wrench f1 = Wrench::Zero();
  Wrench f2 = Wrench::Zero();
  std::optional<Eigen::Vector3d> v;  // fingers' velocity relative to the object, grasp frame
};

enum class EventKind { kPhaseStart, kPhaseEnd, kSettled, kContact, kStop, kAbort };
const char* to_string(EventKind kind);

struct Event {
  double t = 0.0;
  EventKind kind = EventKind::kPhaseStart;
  std::optional<Phase> phase;
  std::optional<int> step;
  std::optional<double> width;        // contact events
  std::optional<std::string> reason;  // abort events
  // How many samples came before this event in the file: the event sits between
  // samples[sample_index - 1] and samples[sample_index].
  std::size_t sample_index = 0;
};

struct Trace {
  TraceHeader header;
  std::vector<Sample> samples;
  std::vector<Event> events;
};

// Strict reader: a malformed line, a missing required field, a value of the wrong type or range, a
// NaN or infinite number, a decreasing `t` → an error "line N: field F: reason". Unknown fields are
// ignored (trace-v1.md). Blank lines are skipped. A line longer than kMaxTraceLineBytes (without
// its '\n') is an error naming the line and the bound: a trace comes from outside (a file, an
// import), and one endless line must not make the reader allocate whatever it holds.
inline constexpr std::size_t kMaxTraceLineBytes = 65536;  // 64 KiB; real lines are < 1 KiB
Result<Trace> read_trace(std::istream& in);

// One header line, then samples and events in file order (events placed by sample_index).
Status write_trace(std::ostream& out, const Trace& trace);

}  // namespace palpa::estimation
