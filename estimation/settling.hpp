// Which samples of a step to average (trace-v1.md "settled"): those after the step's `settled`
// event where the trace has one, otherwise those after the motion of the step has been detected
// to end (rotation and width steady).
#pragma once

#include <cstddef>
#include <vector>

#include "estimation/trace.hpp"

namespace palpa::estimation {

struct StepWindow {
  int step = 0;
  std::size_t first = 0;    // first sample of the step
  std::size_t begin = 0;    // first settled sample to average
  std::size_t end = 0;      // one past the last sample of the step
  bool from_event = false;  // begin came from a `settled` event
  std::size_t size() const { return end - begin; }
};

struct SettlingOptions {
  double width_tolerance = 20e-6;    // m: a step is still moving while the width is further off
  double rotation_tolerance = 1e-4;  // rad (Frobenius distance) for R
  double detected_margin = 0.1;      // s skipped after detected settling (the force catches up)
  std::size_t min_samples = 5;       // fewer settled samples: the step is left out
};

// One window per step of `phase`, in order (a step's samples are the consecutive samples of that
// phase with that step number).
std::vector<StepWindow> settled_windows(const Trace& trace, Phase phase,
                                        const SettlingOptions& options = {});

}  // namespace palpa::estimation
