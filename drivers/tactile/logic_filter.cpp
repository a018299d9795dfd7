#include "drivers/tactile/logic_filter.hpp"

namespace palpa::tactile {

LogicFilter::LogicFilter(double threshold, int max_rejections) noexcept
    : threshold_(threshold), max_rejections_(max_rejections < 0 ? 0 : max_rejections) {}

FilterVerdict LogicFilter::process(const Volts& sample) noexcept {
  if (!have_last_) {
    last_ = sample;
    have_last_ = true;
    return FilterVerdict::kAccepted;
  }
  // Written so that a NaN jump would count as a glitch; volts from 12-bit counts are finite anyway.
  const double jump = (sample - last_).cwiseAbs().maxCoeff();
  if (!(jump <= threshold_)) {
    if (run_ < max_rejections_) {
      ++run_;
      ++rejected_;
      return FilterVerdict::kRejected;
    }
    run_ = 0;
    ++forced_;
    last_ = sample;
    return FilterVerdict::kForced;
  }
  run_ = 0;
  last_ = sample;
  return FilterVerdict::kAccepted;
}

void LogicFilter::reset() noexcept {
  run_ = 0;
  have_last_ = false;
}

}  // namespace palpa::tactile
