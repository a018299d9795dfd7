// The logic filter of protocols.md §2.6: a sample in which any taxel moved more than a threshold
// from the last accepted sample is rejected as a glitch; after a run of rejections the sample is
// accepted anyway (the signal really moved) and the verdict says so. Pure; allocates nothing.
#pragma once

#include "drivers/tactile/types.hpp"

#include <cstdint>

namespace palpa::tactile {

enum class FilterVerdict {
  kAccepted,
  kRejected,
  kForced,  // accepted after `max_rejections` consecutive rejections: an error worth reporting
};

class LogicFilter {
 public:
  static constexpr double kDefaultThreshold = 0.05;  // V, TSR launch value (node default 0.1)
  static constexpr int kDefaultMaxRejections = 5;
  // The threshold is per sample, and TSR's is for its 500 Hz loop (§2.6, launch rate): a change
  // per 2 ms. A link with fewer frames per second (the WSG 50's script, ~50 Hz: §2.8) sees the
  // same motion as proportionally larger changes between frames; its threshold keeps TSR's volts
  // per second. (At 0.05 V per frame a fast move through the script was rejected five frames
  // running: 120 ms without a sample, past explorer.max_finger_age.)
  static constexpr double kThresholdRate = 500.0;  // Hz
  static constexpr double threshold_for_rate(double frames_per_second) noexcept {
    return frames_per_second > 0.0 && frames_per_second < kThresholdRate
               ? kDefaultThreshold * kThresholdRate / frames_per_second
               : kDefaultThreshold;
  }

  explicit LogicFilter(double threshold = kDefaultThreshold,
                       int max_rejections = kDefaultMaxRejections) noexcept;

  // The first sample (and the first after reset()) is accepted: there is nothing to compare with.
  FilterVerdict process(const Volts& sample) noexcept;
  void reset() noexcept;

  int consecutive_rejections() const noexcept { return run_; }
  std::uint64_t rejected() const noexcept { return rejected_; }
  std::uint64_t forced() const noexcept { return forced_; }

 private:
  double threshold_;
  int max_rejections_;
  int run_ = 0;
  bool have_last_ = false;
  std::uint64_t rejected_ = 0;
  std::uint64_t forced_ = 0;
  Volts last_ = Volts::Zero();
};

}  // namespace palpa::tactile
