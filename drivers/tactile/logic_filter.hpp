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
