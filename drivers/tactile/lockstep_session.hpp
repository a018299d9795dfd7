// The lock-step exchange of protocols.md §2.3 over a FingerLink: send 'a', read exactly 50 bytes
// before a deadline, hand them to the TactileFinger, repeat at the configured rate. On a timeout, a
// short read or a bad frame: flush, optionally re-handshake 'z' → 'x', and go on. A lost link is
// reopened every reconnect_interval. Every byte both ways can be seen through the tap.
//
// At a fixed rate, requests go out on a grid of whole periods of the steady clock, so that the
// sessions of one io_context (both fingers) wake together; one timer per session serves as both the
// pace and the frame deadline (one wait per frame instead of three timer operations). The answer is
// collected on the next grid point, with the next request (collect_on_next_request): one wake-up
// per period for all fingers, the links out of the reactor in between (FingerLink::idle).
//
// Paced by the FRI cycle (request_on_cycle, the cell's every k-th cycle): the request goes out in
// the cycle, before the cycle's answer, and its frame is read as it arrives. The cell's clock is
// then the FRI stream (issue 18): a sample belongs to the cycle that asked for it, and a simulated
// cell in lockstep answers it at that cycle's world time. While the cycles come, the session's own
// grid waits; when they stop (no FRI stream) it takes over again after cycle_fallback.
#pragma once

#include "drivers/tactile/finger.hpp"
#include "drivers/tactile/link.hpp"

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <span>

namespace palpa::tactile {

enum class TapDirection { kToFinger, kFromFinger };
// Sees every byte written and read, with the time it was handed to / received from the link, e.g.
// for a later recorder. Runs on the io_context thread; must not block.
using TapHook = std::function<void(TapDirection, std::span<const std::uint8_t>, Clock::time_point)>;
// Sees the end of the link, once per opening: the first read or write that ended with end of file
// or failed while the link was open (the error; not the session's own cancel or close), with its
// time, before the session closes its end. E.g. for the recorder, beside the tapped bytes.
using EndTapHook = std::function<void(const error_code&, Clock::time_point)>;

struct LockstepOptions {
  double rate = 500.0;  // requests per second; 0 = as fast as the finger answers
  // 50 bytes + the request take 0.51 ms at 1 Mbaud and 4.4 ms at 115 200 baud (§2.8).
  Clock::duration frame_deadline = std::chrono::milliseconds(20);
  Clock::duration handshake_deadline = std::chrono::milliseconds(20);
  Clock::duration reconnect_interval = std::chrono::milliseconds(200);
  bool handshake_on_open = true;      // 'z' → 'x' before the first request (the Lua script does)
  bool handshake_on_recovery = true;  // and after a timeout, short read or bad frame
  // At a fixed rate, with a frame deadline no shorter than the period: the answer is read when the
  // next request is due (with a read that does not wait), not when it arrives, so that one
  // wake-up per period serves the answers and the requests of all fingers on the io_context
  // (issue 5: the wake-ups are the cost). The wrench is then up to a period later and stamped when
  // read. An answer not complete by then is read as it arrives, up to its deadline.
  bool collect_on_next_request = true;
  // A replay's clock (the capture's time reached, docs/capture.md "Replay"): when set, the frame
  // and handshake deadlines are judged on it, so that a replay times out where the capture did and
  // not where a slow build falls behind. Their timers still wake on the steady clock; a deadline
  // passed there but not on this clock is checked again shortly. Empty: the steady clock.
  std::function<Clock::time_point()> clock;
  // Paced by the FRI cycle: this long after the last request_on_cycle() without another, the
  // session requests on its own grid again.
  Clock::duration cycle_fallback = std::chrono::milliseconds(50);
};

class LockstepSession : public std::enable_shared_from_this<LockstepSession> {
 public:
  static std::shared_ptr<LockstepSession> create(asio::io_context& io,
                                                 std::shared_ptr<TactileFinger> finger,
                                                 std::unique_ptr<FingerLink> link,
                                                 LockstepOptions options);
  LockstepSession(const LockstepSession&) = delete;
  LockstepSession& operator=(const LockstepSession&) = delete;

  void start();  // opens the link (and starts the finger's watchdog)
  void stop();   // closes the link; after the pending handlers ran, nothing is left
  // The FRI cycle asks for a frame (on the cycle path: one non-blocking write of one byte, no
  // allocation beyond asio's recycled operations). False, and nothing sent, while a frame is still
  // on its way or the link is (re)opening or recovering.
  // Only allocation failure can throw here (asio's operations, the write's completion): then ending
  // the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  bool request_on_cycle() noexcept;
  // Bytes that have arrived for the frame being read and no read has taken yet (0 while no read is
  // outstanding: a frame collected on the grid is not the cycle's). The FRI cycle has them read
  // first (fri::ClientSession::ReadFirst).
  std::size_t bytes_waiting() noexcept { return reading_ ? link_->bytes_waiting() : 0; }
  void set_tap(TapHook tap) { tap_ = std::move(tap); }
  void set_end_tap(EndTapHook tap) { end_tap_ = std::move(tap); }

  const TactileFinger& finger() const noexcept { return *finger_; }
  const FingerLink& link() const noexcept { return *link_; }
  const std::string& last_error() const noexcept { return last_error_; }

 private:
  LockstepSession(asio::io_context& io, std::shared_ptr<TactileFinger> finger,
                  std::unique_ptr<FingerLink> link, LockstepOptions options);
  enum class Phase { kIdle, kOpening, kHandshake, kRequest, kWaiting };

  void open();
  void schedule_reopen();
  void handshake();
  void read_handshake();
  void schedule_request();
  void request();
  void await_frame();
  void collect();
  void read_frame();
  void frame_received(bool on_grid);  // on_grid: collected when the pace timer fired
  void arm_deadline(std::uint64_t generation, Clock::duration after);
  void on_deadline(std::uint64_t generation);
  Clock::time_point clock_now() const { return options_.clock ? options_.clock() : Clock::now(); }
  bool due_passed() const { return !options_.clock || options_.clock() >= due_; }
  void arm_pace(Clock::time_point at);
  void on_pace();
  void restart_grid(Clock::time_point now);
  void advance_grid();
  void frame_complete(bool on_grid);
  // Only allocation failure can throw here (asio's operations): then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  void adopt_grid_request() noexcept;
  void recover();
  void lost(const char* what, const error_code& ec);
  void write(std::span<const std::uint8_t> bytes, std::function<void()> then);
  void tap(TapDirection direction, std::span<const std::uint8_t> bytes);

  std::shared_ptr<TactileFinger> finger_;
  std::unique_ptr<FingerLink> link_;
  LockstepOptions options_;
  asio::steady_timer pace_;
  asio::steady_timer deadline_;
  TapHook tap_;
  EndTapHook end_tap_;
  bool running_ = false;
  bool timed_out_ = false;
  std::uint64_t generation_ = 0;       // tells a stale deadline from the current one
  std::uint64_t pace_generation_ = 0;  // tells a stale pace wait from the current one
  Clock::duration period_{};           // 1 / rate; zero: as fast as the finger answers
  Clock::time_point frame_due_{};      // the running request's deadline (rate > 0)
  Clock::time_point due_{};            // the running wait's deadline on options_.clock
  Clock::time_point pace_target_{};    // when the pace timer is armed to fire
  bool reading_ = false;               // an async read of the frame is outstanding
  bool cycle_request_ = false;         // the running request came from request_on_cycle()
  // The running request is the grid's and its frame is awaited on the grid (await_frame): a cycle
  // that adopts it must read the frame as it arrives, with its own deadline.
  bool grid_wait_ = false;
  Phase phase_ = Phase::kIdle;
  Clock::time_point next_request_{};
  Frame frame_{};
  std::size_t got_ = 0;
  std::array<std::uint8_t, 64> reply_{};
  std::string last_error_;
};

}  // namespace palpa::tactile
