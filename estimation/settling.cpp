#include "estimation/settling.hpp"

#include <algorithm>
#include <cmath>

namespace palpa::estimation {
namespace {

// Index of the first sample after which the step's rotation and width no longer move.
std::size_t detect_settled(const Trace& trace, std::size_t first, std::size_t end,
                           const SettlingOptions& options) {
  const auto& s = trace.samples;
  // Reference: the median width of the last fifth of the step, the last rotation.
  const std::size_t tail = first + (end - first) * 4 / 5;
  std::vector<double> widths;
  for (std::size_t i = tail; i < end; ++i) {
    widths.push_back(s[i].width);
  }
  std::nth_element(widths.begin(), widths.begin() + static_cast<std::ptrdiff_t>(widths.size() / 2),
                   widths.end());
  const double w_ref = widths[widths.size() / 2];
  const auto& r_ref = s[end - 1].rotation;
  std::size_t settled = first;
  for (std::size_t i = first; i < end; ++i) {
    bool moving = std::abs(s[i].width - w_ref) > options.width_tolerance;
    if (r_ref && s[i].rotation) {
      moving = moving || (*s[i].rotation - *r_ref).norm() > options.rotation_tolerance;
    }
    if (moving) {
      settled = i + 1;
    }
  }
  if (settled >= end) {
    return end;
  }
  const double t0 = s[settled].t + options.detected_margin;
  while (settled < end && s[settled].t < t0) {
    ++settled;
  }
  return settled;
}

}  // namespace

std::vector<StepWindow> settled_windows(const Trace& trace, Phase phase,
                                        const SettlingOptions& options) {
  std::vector<StepWindow> windows;
  const auto& s = trace.samples;
  std::size_t i = 0;
  while (i < s.size()) {
    if (s[i].phase != phase) {
      ++i;
      continue;
    }
    StepWindow w;
    w.step = s[i].step;
    w.first = i;
    std::size_t j = i;
    while (j < s.size() && s[j].phase == phase && s[j].step == w.step) {
      ++j;
    }
    w.end = j;
    // The settled event of this step lies between its first sample (inclusive: an event before
    // the step's first sample refers to it as well) and its end.
    std::optional<std::size_t> event_index;
    for (const Event& e : trace.events) {
      if (e.kind == EventKind::kSettled && e.phase == phase && e.step == w.step &&
          e.sample_index >= w.first && e.sample_index < w.end) {
        event_index = e.sample_index;
        break;
      }
    }
    if (event_index) {
      w.begin = *event_index;
      w.from_event = true;
    } else {
      w.begin = detect_settled(trace, w.first, w.end, options);
    }
    if (w.size() >= options.min_samples) {
      windows.push_back(w);
    }
    i = j;
  }
  return windows;
}

}  // namespace palpa::estimation
