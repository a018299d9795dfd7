// Simulated time for the fingertip emulator: the one place it reads the time, so that the world
// simulation can later run it faster than real time (or step it by hand in a test).
#pragma once

#include <chrono>

namespace palpa::sim::tactile {

class SimClock {
 public:
  SimClock() = default;
  SimClock(const SimClock&) = delete;
  SimClock& operator=(const SimClock&) = delete;
  virtual ~SimClock() = default;
  virtual double now() const = 0;  // s since the simulation started
};

// Wall time since construction, times `scale` (1 = real time).
class RealTimeClock final : public SimClock {
 public:
  explicit RealTimeClock(double scale = 1.0)
      : start_(std::chrono::steady_clock::now()), scale_(scale) {}
  double now() const override {
    return scale_ *
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
  double scale_;
};

// Moves only when told to.
class ManualClock final : public SimClock {
 public:
  double now() const override { return t_; }
  void set(double t) { t_ = t; }
  void advance(double dt) { t_ += dt; }

 private:
  double t_ = 0.0;
};

}  // namespace palpa::sim::tactile
