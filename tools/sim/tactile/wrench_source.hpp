// Where a simulated finger's true wrench comes from: scripted for now, the world simulation later.
#pragma once

#include "drivers/tactile/types.hpp"

#include <functional>
#include <utility>
#include <vector>

namespace palpa::sim::tactile {

using palpa::tactile::Wrench;

class WrenchSource {
 public:
  WrenchSource() = default;
  WrenchSource(const WrenchSource&) = delete;
  WrenchSource& operator=(const WrenchSource&) = delete;
  virtual ~WrenchSource() = default;
  // The wrench the object exerts on the finger at simulated time t (s), sensor frame, N and N·m.
  virtual Wrench wrench_at(double t) = 0;
};

// A wrench given as a function of time.
class FunctionWrenchSource final : public WrenchSource {
 public:
  explicit FunctionWrenchSource(std::function<Wrench(double)> f) : f_(std::move(f)) {}
  Wrench wrench_at(double t) override { return f_(t); }

 private:
  std::function<Wrench(double)> f_;
};

// Piecewise-linear between keyframes (sorted by time), held before the first and after the last.
class KeyframeWrenchSource final : public WrenchSource {
 public:
  struct Keyframe {
    double t;
    Wrench wrench;
  };
  explicit KeyframeWrenchSource(std::vector<Keyframe> keyframes) : keys_(std::move(keyframes)) {}
  Wrench wrench_at(double t) override {
    if (keys_.empty()) {
      return Wrench::Zero();
    }
    if (t <= keys_.front().t) {
      return keys_.front().wrench;
    }
    for (std::size_t i = 1; i < keys_.size(); ++i) {
      if (t <= keys_[i].t) {
        const double span = keys_[i].t - keys_[i - 1].t;
        const double a = span > 0.0 ? (t - keys_[i - 1].t) / span : 1.0;
        return (1.0 - a) * keys_[i - 1].wrench + a * keys_[i].wrench;
      }
    }
    return keys_.back().wrench;
  }

 private:
  std::vector<Keyframe> keys_;
};

}  // namespace palpa::sim::tactile
