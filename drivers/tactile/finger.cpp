#include "drivers/tactile/finger.hpp"

#include <algorithm>
#include <utility>

namespace palpa::tactile {

const char* to_string(FingerState state) noexcept {
  switch (state) {
    case FingerState::kConnecting:
      return "connecting";
    case FingerState::kBiasing:
      return "biasing";
    case FingerState::kOk:
      return "ok";
    case FingerState::kFault:
      return "fault";
  }
  return "?";
}

std::shared_ptr<TactileFinger> TactileFinger::create(asio::io_context& io,
                                                     std::shared_ptr<const Calibration> calibration,
                                                     FingerOptions options) {
  return std::shared_ptr<TactileFinger>(
      new TactileFinger(io, std::move(calibration), std::move(options)));
}

TactileFinger::TactileFinger(asio::io_context& io, std::shared_ptr<const Calibration> calibration,
                             FingerOptions options)
    : options_(std::move(options)),
      pipeline_(std::move(calibration), options_.pipeline),
      watchdog_(io) {}

void TactileFinger::start() {
  running_ = true;
  const auto t = now();
  last_frame_ = t;
  window_start_ = t;
  window_frames_ = 0;
  if (options_.clock) {
    // A replay's capture starts with the connection prologues and leaves out the idle polling
    // before the run (docs/capture.md): silence before the first frame is not the finger's.
    watching_ = false;
    return;
  }
  watching_ = true;
  arm_watchdog();
}

void TactileFinger::tick() {
  if (running_ && options_.clock) {
    check_watchdog(now());
  }
}

void TactileFinger::stop() {
  running_ = false;
  watchdog_.cancel();
}

void TactileFinger::arm_watchdog() {
  // Checked four times per fault_after: silence is reported at most 1.25 × fault_after late. The
  // checks fall on whole multiples of that interval of the steady clock, so that the watchdogs of
  // the fingers on one io_context wake the thread together.
  const auto interval = std::max<Clock::duration>(options_.fault_after / 4, Clock::duration(1));
  const auto now = Clock::now();
  watchdog_.expires_at(Clock::time_point((now.time_since_epoch() / interval + 1) * interval));
  watchdog_.async_wait([self = shared_from_this()](error_code ec) {
    if (ec || !self->running_) {
      return;
    }
    self->check_watchdog(Clock::now());
    self->arm_watchdog();
  });
}

void TactileFinger::check_watchdog(Clock::time_point now) {
  if (watching_ && reading_.state != FingerState::kFault &&
      now - last_frame_ > options_.fault_after) {
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(now - last_frame_).count();
    set_state(FingerState::kFault, options_.name + ": no frame for " + std::to_string(ms) + " ms");
  }
  if (now - window_start_ >= options_.rate_window) {
    const double seconds = std::chrono::duration<double>(now - window_start_).count();
    stats_.rate = static_cast<double>(window_frames_) / seconds;
    window_start_ = now;
    window_frames_ = 0;
  }
}

void TactileFinger::accept_frame(std::span<const std::uint8_t> frame, Clock::time_point stamp) {
  if (!running_) {
    return;
  }
  Wrench wrench;
  const FrameOutcome outcome = pipeline_.process(frame, wrench);
  if (outcome == FrameOutcome::kBadFrame) {
    ++stats_.bad_frames;
    return;
  }
  ++stats_.frames;
  ++window_frames_;
  last_frame_ = options_.clock ? now() : stamp;
  watching_ = true;
  switch (outcome) {
    case FrameOutcome::kGlitch:
      ++stats_.glitches;
      break;
    case FrameOutcome::kBiasing:
      if (reading_.state != FingerState::kBiasing) {
        set_state(FingerState::kBiasing, {});
      }
      break;
    case FrameOutcome::kWrench:
    case FrameOutcome::kWrenchForced: {
      const bool forced = outcome == FrameOutcome::kWrenchForced;
      if (forced) {
        ++stats_.forced;
      }
      ++stats_.wrenches;
      reading_.sample.wrench = wrench;
      reading_.sample.stamp = stamp;
      reading_.sample.seq = stats_.frames;
      reading_.sample.forced = forced;
      if (reading_.state != FingerState::kOk) {
        set_state(FingerState::kOk, {});
      }
      reading_.valid = true;
      if (on_sample_) {
        on_sample_(reading_.sample);
      }
      break;
    }
    case FrameOutcome::kBadFrame:
      break;
  }
}

void TactileFinger::request_bias(int samples) {
  pipeline_.bias().recompute(samples);
}

void TactileFinger::on_sample(std::function<void(const FingerSample&)> callback) {
  on_sample_ = std::move(callback);
}

void TactileFinger::on_state(std::function<void(FingerState, const std::string&)> callback) {
  on_state_ = std::move(callback);
}

void TactileFinger::link_up() {
  ++stats_.connects;
  if (options_.rebias_on_reconnect && stats_.connects > 1) {
    pipeline_.reset();
  }
}

void TactileFinger::link_down(const std::string& reason, bool was_up) {
  if (was_up) {
    ++stats_.disconnects;
  }
  if (reading_.state != FingerState::kFault) {
    set_state(FingerState::kFault, options_.name + ": " + reason);
  }
}

void TactileFinger::set_state(FingerState state, const std::string& reason) {
  reading_.state = state;
  reading_.valid = state == FingerState::kOk;
  if (state == FingerState::kFault) {
    ++stats_.faults;
    fault_reason_ = reason;
  }
  if (on_state_) {
    on_state_(state, reason);
  }
}

}  // namespace palpa::tactile
