// The two clocks of sim_clock.hpp and their timers.
#include "tools/sim/wsg50/sim_clock.hpp"

#include <algorithm>
#include <chrono>
#include <optional>

namespace palpa::sim {

namespace {

class SteadyTimer final : public SimTimer {
 public:
  SteadyTimer(asio::io_context& io, ScaledSteadyClock::Real::time_point start, double scale)
      : timer_(io), start_(start), scale_(scale) {}
  // Asio's cancel() throws only if the OS refuses an operation on a timer palpa owns.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  ~SteadyTimer() override { timer_.cancel(); }

  void start(double at, std::function<void()> fire) override {
    timer_.expires_at(start_ + std::chrono::duration_cast<ScaledSteadyClock::Real::duration>(
                                   std::chrono::duration<double>(at / scale_)));
    // The callback runs only if this timer still exists and was not restarted or cancelled: a
    // cancelled wait completes with operation_aborted, and the destructor cancels.
    timer_.async_wait([fire = std::move(fire)](error_code ec) {
      if (!ec) {
        fire();
      }
    });
  }
  void cancel() override { timer_.cancel(); }

 private:
  asio::steady_timer timer_;
  ScaledSteadyClock::Real::time_point start_;
  double scale_;
};

class SteppedTimer final : public SimTimer {
 public:
  explicit SteppedTimer(std::weak_ptr<SteppedClock::State> state) : state_(std::move(state)) {}
  ~SteppedTimer() override { cancel(); }

  void start(double at, std::function<void()> fire) override {
    cancel();
    if (auto s = state_.lock()) {
      key_ = {at, s->next_order++};
      s->due.emplace(*key_, std::move(fire));
    }
  }
  void cancel() override {
    if (!key_) {
      return;
    }
    if (auto s = state_.lock()) {
      s->due.erase(*key_);  // already fired: erases nothing
    }
    key_.reset();
  }

 private:
  std::weak_ptr<SteppedClock::State> state_;
  std::optional<std::pair<double, std::uint64_t>> key_;
};

}  // namespace

ScaledSteadyClock::ScaledSteadyClock(asio::io_context& io, double scale)
    : io_(io), scale_(scale > 0 ? scale : 1.0), start_(Real::now()) {}

double ScaledSteadyClock::now() const {
  return std::chrono::duration<double>(Real::now() - start_).count() * scale_;
}

std::unique_ptr<SimTimer> ScaledSteadyClock::make_timer() {
  return std::make_unique<SteadyTimer>(io_, start_, scale_);
}

SteppedClock::SteppedClock() : state_(std::make_shared<State>()) {}

double SteppedClock::now() const {
  return state_->now;
}

std::unique_ptr<SimTimer> SteppedClock::make_timer() {
  return std::make_unique<SteppedTimer>(state_);
}

void SteppedClock::advance_to(double t) {
  State& s = *state_;
  while (!s.due.empty() && s.due.begin()->first.first <= t) {
    auto node = s.due.extract(s.due.begin());
    s.now = std::max(s.now, node.key().first);
    node.mapped()();  // may start or cancel timers, this one's slot is already free
  }
  s.now = std::max(s.now, t);
}

std::size_t SteppedClock::pending() const {
  return state_->due.size();
}

}  // namespace palpa::sim
