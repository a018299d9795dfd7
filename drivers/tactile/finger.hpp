// One fingertip sensor as the rest of palpa sees it: frames in (from a lock-step session on a
// serial line or a TCP bridge, or from the WSG 50's 0xB0 script response, protocols.md §1.8/§1.9),
// the latest calibrated wrench out, with its timestamp and sequence number, counters, and a
// watchdog that turns silence into a fault within a configured time — never into a zero wrench.
//
// Runs on one io_context thread; latest() is read from that thread (no locks,
// docs/architecture.md).
#pragma once

#include "drivers/tactile/finger_pipeline.hpp"
#include "palpa/asio.hpp"

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

namespace palpa::tactile {

using Clock = std::chrono::steady_clock;

enum class FingerState {
  kConnecting,  // no frame yet (or since the link came back)
  kBiasing,     // frames arrive, the bias is being estimated: no wrench yet
  kOk,          // wrenches flow
  kFault,       // no good frame within fault_after, or the link is down
};
const char* to_string(FingerState state) noexcept;

struct FingerSample {
  Wrench wrench = Wrench::Zero();
  Clock::time_point
      stamp{};  // when the frame's last byte was read (LockstepOptions::collect_on_next_request)
  std::uint64_t seq = 0;  // frames received on this finger so far, this one included
  bool forced = false;    // accepted by the logic filter after a run of rejections
};

struct FingerReading {
  bool valid =
      false;  // state == kOk: `sample` is current. Otherwise it is the last good one, if any
  FingerState state = FingerState::kConnecting;
  FingerSample sample;
};

struct FingerStats {
  std::uint64_t frames = 0;       // 50-byte answers received and decoded
  std::uint64_t wrenches = 0;     // of those, turned into a wrench
  std::uint64_t requests = 0;     // 'a' sent (lock-step sessions)
  std::uint64_t timeouts = 0;     // nothing arrived before the deadline
  std::uint64_t short_reads = 0;  // part of a frame arrived before the deadline
  std::uint64_t bad_frames = 0;   // rejected by the decoder (§2.3: high nibble not zero)
  std::uint64_t glitches = 0;     // rejected by the logic filter (§2.6)
  std::uint64_t forced = 0;       // accepted by the logic filter after 5 rejections (§2.6)
  std::uint64_t handshakes = 0;   // 'z' → 'x' completed
  std::uint64_t handshake_failures = 0;
  std::uint64_t connects = 0;     // link (re)opened
  std::uint64_t disconnects = 0;  // link lost
  std::uint64_t faults = 0;       // transitions into kFault
  std::uint64_t bytes_in = 0;
  std::uint64_t bytes_out = 0;
  double rate = 0.0;  // frames per second over the last completed window
};

struct FingerOptions {
  std::string name = "finger";
  PipelineOptions pipeline;
  Clock::duration fault_after = std::chrono::milliseconds(100);
  Clock::duration rate_window = std::chrono::seconds(1);
  bool rebias_on_reconnect = true;  // a re-plugged finger has a new bias
  // A replay's clock (the capture's time reached, docs/capture.md "Replay"): when set, silence is
  // measured on it, from the first frame on, and checked by tick() (no watchdog timer), so that a
  // replay's faults depend on the capture, not on how fast the build runs. Empty: the steady clock.
  std::function<Clock::time_point()> clock;
};

class TactileFinger : public std::enable_shared_from_this<TactileFinger> {
 public:
  static std::shared_ptr<TactileFinger> create(asio::io_context& io,
                                               std::shared_ptr<const Calibration> calibration,
                                               FingerOptions options);
  TactileFinger(const TactileFinger&) = delete;
  TactileFinger& operator=(const TactileFinger&) = delete;

  // Starts and stops the watchdog. After stop() no callback runs.
  void start();
  void stop();
  // With FingerOptions::clock: the watchdog's check, at the clock's present time (the replay calls
  // it at each of its steps). Without, nothing (the watchdog timer checks).
  void tick();

  // The receiving side for any frame source: one 50-byte frame and the time it arrived. A wrong
  // length or a bad frame is counted and dropped. This is what the WSG 50 session's finger-frame
  // callback calls for frames carried in the 0xB0 script response.
  void accept_frame(std::span<const std::uint8_t> frame, Clock::time_point stamp);

  const FingerReading& latest() const noexcept { return reading_; }
  const FingerStats& stats() const noexcept { return stats_; }
  FingerState state() const noexcept { return reading_.state; }
  const std::string& fault_reason() const noexcept { return fault_reason_; }
  const std::string& name() const noexcept { return options_.name; }
  const FingerPipeline& pipeline() const noexcept { return pipeline_; }

  // Re-estimate the bias over `samples` frames (≤ 0: the configured count), e.g. a tare in free
  // air.
  void request_bias(int samples = 0);

  // Called on every new wrench, after latest() was updated.
  void on_sample(std::function<void(const FingerSample&)> callback);
  // Called on every state change, with the reason when the new state is kFault.
  void on_state(std::function<void(FingerState, const std::string&)> callback);

  // For the sessions that feed this finger: link events and lock-step counters.
  void link_up();
  // The link went down (`was_up`) or could not be opened: a fault, reported once per outage.
  void link_down(const std::string& reason, bool was_up = true);
  FingerStats& counters() noexcept { return stats_; }

 private:
  TactileFinger(asio::io_context& io, std::shared_ptr<const Calibration> calibration,
                FingerOptions options);
  void set_state(FingerState state, const std::string& reason);
  void arm_watchdog();
  void check_watchdog(Clock::time_point now);
  Clock::time_point now() const { return options_.clock ? options_.clock() : Clock::now(); }

  FingerOptions options_;
  FingerPipeline pipeline_;
  asio::steady_timer watchdog_;
  bool running_ = false;
  FingerReading reading_;
  FingerStats stats_;
  std::string fault_reason_;
  Clock::time_point last_frame_{};
  bool watching_ = false;  // silence counts (with a clock: from the first frame on)
  Clock::time_point window_start_{};
  std::uint64_t window_frames_ = 0;
  std::function<void(const FingerSample&)> on_sample_;
  std::function<void(FingerState, const std::string&)> on_state_;
};

}  // namespace palpa::tactile
