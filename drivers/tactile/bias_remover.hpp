// Bias removal of protocols.md §2.6: discard the first samples after (re)start, average the next N
// per taxel, then subtract that bias from every sample. Pure; allocates nothing.
#pragma once

#include "drivers/tactile/types.hpp"

namespace palpa::tactile {

class BiasRemover {
 public:
  static constexpr int kDefaultDiscard = 10;   // §2.6
  static constexpr int kDefaultAverage = 100;  // §2.6 `default_num_samples`

  explicit BiasRemover(int discard = kDefaultDiscard, int average = kDefaultAverage) noexcept;

  // Feeds one raw sample. Returns true and writes raw − bias to `out` once a bias is known. Before
  // the first bias, nothing comes out (§2.6: nothing is published before it). While a requested
  // recomputation runs, the previous bias stays applied and switches when the new one is complete.
  bool process(const Volts& raw, Volts& out) noexcept;

  // Starts a new estimate over `average` samples (≤ 0: the configured default), after discarding
  // the configured number again.
  void recompute(int average = 0) noexcept;
  // Forgets the bias (e.g. after the finger was re-plugged): nothing comes out until a new one.
  void reset() noexcept;

  bool ready() const noexcept { return have_bias_; }
  bool collecting() const noexcept { return collecting_; }
  int samples_left() const noexcept;
  const Volts& bias() const noexcept { return bias_; }

 private:
  int discard_;
  int average_default_;
  int average_target_;
  int seen_ = 0;  // samples fed since the estimate started
  bool collecting_ = true;
  bool have_bias_ = false;
  Volts sum_ = Volts::Zero();
  Volts bias_ = Volts::Zero();
};

}  // namespace palpa::tactile
