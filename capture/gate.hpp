// What of a byte-stream device's exchange goes into a run's capture (docs/capture.md, "A run's
// capture"). A capture starts at the run, but a replay starts the sessions from scratch: the WSG 50
// session connects, enables its auto-updates and is homed (protocols.md §1.3, §1.7), a fingertip
// session shakes hands 'z' → 'x' (§2.3). So each stream keeps its connection prologue — the bytes
// from the (re)connection until the session is ready — and the run's capture begins with it; the
// run itself is recorded from the first frame boundary after the recorder was set, so the replayed
// session never sees half a frame:
//   - WSG 50: the prologue runs from the connection to the first frame boundary after homing; the
//     run part starts, per direction, at the first frame boundary (AA AA AA, id, length, payload,
//     CRC: §1.2) after the recorder was set (drivers/wsg50/frame_boundary.hpp finds them).
//   - a fingertip: the prologue runs from the last handshake 'z' to the first request 'a'; the run
//     part starts with the first 'a' after the recorder was set (lock-step: nothing is in flight
//     then), where the fingertip bias is also re-estimated (the run controller asks for it)
//     (drivers/tactile/frame_boundary.hpp tells the requests).
// Everything runs on the io_context thread. The prologue's storage is reserved at construction.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "capture/format.hpp"
#include "drivers/wsg50/frame_boundary.hpp"

namespace palpa::capture {

enum class GateKind { kWsg50, kFinger };

class CaptureGate {
 public:
  static constexpr std::size_t kPrologueBytes = std::size_t{64} * 1024;
  static constexpr std::size_t kPrologueRecords = 1024;

  struct Entry {
    Direction direction = Direction::kToDevice;
    Timestamp time{};
    std::size_t offset = 0;  // into bytes()
    std::size_t size = 0;
  };

  CaptureGate(Device device, GateKind kind);

  // Every chunk the session reads or writes, in order. Returns the part of it that belongs to the
  // run's capture (empty while no run is being recorded or before its first frame boundary).
  std::span<const std::uint8_t> observe(Direction direction, Timestamp time,
                                        std::span<const std::uint8_t> bytes);

  // WSG 50: the link went down, the next connection starts a new prologue.
  void connection_lost();
  // WSG 50: homed; the prologue ends at the next frame boundary of the device's stream.
  void session_ready();

  // A run's capture starts (from the next frame boundary) or ends.
  void arm();
  void disarm();
  // Fingertip: true once, at the chunk with the first request after arm_request() (the point where
  // the run's fingertip bias restarts).
  void arm_request() { request_armed_ = true; }
  bool take_request_started();

  Device device() const { return device_; }
  const std::vector<Entry>& prologue() const { return entries_; }
  std::span<const std::uint8_t> bytes(const Entry& e) const {
    return {arena_.data() + e.offset, e.size};
  }
  // The prologue did not fit its reserved storage: a replay of the run will diverge at its start.
  bool prologue_overflowed() const { return overflowed_; }
  bool prologue_complete() const { return !collecting_; }

 private:
  void keep(Direction direction, Timestamp time, std::span<const std::uint8_t> bytes);
  void reset_prologue();

  Device device_;
  GateKind kind_;
  bool collecting_ = true;  // the prologue is being recorded
  bool closing_ = false;    // WSG 50 homed: stop at the next boundary
  bool overflowed_ = false;
  std::vector<Entry> entries_;
  std::vector<std::uint8_t> arena_;
  bool armed_ = false;
  std::array<bool, 2> open_{};                    // per direction: the run part has started
  std::array<wsg50::FramePosition, 2> frames_{};  // per direction (§1.2)
  bool request_armed_ = false;
  bool request_started_ = false;
};

}  // namespace palpa::capture
