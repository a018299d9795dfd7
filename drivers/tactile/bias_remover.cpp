#include "drivers/tactile/bias_remover.hpp"

namespace palpa::tactile {

BiasRemover::BiasRemover(int discard, int average) noexcept
    : discard_(discard < 0 ? 0 : discard),
      average_default_(average <= 0 ? kDefaultAverage : average),
      average_target_(average_default_) {}

bool BiasRemover::process(const Volts& raw, Volts& out) noexcept {
  if (collecting_) {
    ++seen_;
    if (seen_ > discard_) {
      sum_ += raw;
      if (seen_ == discard_ + average_target_) {
        bias_ = sum_ / static_cast<double>(average_target_);
        have_bias_ = true;
        collecting_ = false;
      }
    }
  }
  if (!have_bias_) {
    return false;
  }
  out = raw - bias_;
  return true;
}

void BiasRemover::recompute(int average) noexcept {
  average_target_ = average <= 0 ? average_default_ : average;
  seen_ = 0;
  sum_.setZero();
  collecting_ = true;
}

void BiasRemover::reset() noexcept {
  recompute(0);
  have_bias_ = false;
  bias_.setZero();
}

int BiasRemover::samples_left() const noexcept {
  return collecting_ ? discard_ + average_target_ - seen_ : 0;
}

}  // namespace palpa::tactile
