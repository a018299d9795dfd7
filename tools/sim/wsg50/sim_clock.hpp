// The emulators' one notion of time: simulated seconds that run `scale` times faster than the
// steady clock, so palpa-sim can later run its world faster than real time. Every timer the WSG 50
// emulator sets goes through to_real().
#pragma once

#include <chrono>

namespace palpa::sim {

class SimClock {
 public:
  using Real = std::chrono::steady_clock;

  explicit SimClock(double scale = 1.0) : scale_(scale > 0 ? scale : 1.0), start_(Real::now()) {}

  double scale() const noexcept { return scale_; }
  // Simulated seconds since construction.
  double now() const noexcept {
    return std::chrono::duration<double>(Real::now() - start_).count() * scale_;
  }
  // The real duration that `sim_seconds` of simulated time take.
  Real::duration to_real(double sim_seconds) const noexcept {
    return std::chrono::duration_cast<Real::duration>(
        std::chrono::duration<double>(sim_seconds / scale_));
  }

 private:
  double scale_;
  Real::time_point start_;
};

}  // namespace palpa::sim
