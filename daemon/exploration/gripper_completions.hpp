// When the explorer learns that a gripper command completed (docs/capture.md, "A run's capture").
//
// The WSG 50 session parses an answer in the handler that read its bytes and posts the command's
// completion handler. Whether that handler runs before or after the next FRI cycle is the
// io_context's business, not the capture's: when the next monitoring datagram is already waiting
// in the same turn (the simulator, and the controller, send it at the same moment), the cycle runs
// first; otherwise the completion does. A replay delivers the same records in the same order but
// its turns are not the live ones, so an explorer told at once saw the completion one cycle
// earlier or later than live now and then (a grasp's settle time, hence the slide, started a cycle
// apart: the FRI commands differed).
//
// So a completion reaches the explorer at a point the capture fixes: at the second FRI cycle
// after the WSG 50 bytes that carried the answer were read. By then its handler has run, whichever
// came first (the session reads on only after posting it, and the FRI session receives one
// datagram per handler). The answer's place is known by the WSG 50 chunks read so far: the answer
// is in the latest one when the handler runs.
//
// io_context thread only; no allocation.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace palpa::daemon {

class GripperCompletions {
 public:
  static constexpr std::size_t kCapacity = 16;

  struct Completion {
    std::uint32_t id = 0;
    bool ok = true;
    std::array<char, 160> message{};  // the gripper's error, cut to fit (empty when ok)
    std::uint64_t due = 0;            // the cycle that hands it to the explorer
    std::string_view text() const { return {message.data(), length}; }
    std::size_t length = 0;
  };

  // At the start of FRI cycle `cycle` (1, 2, ...), with the WSG 50 chunks read so far.
  void cycle_started(std::uint64_t cycle, std::uint64_t reads) noexcept {
    if (cycle != cycle_) {
      reads_before_previous_ = reads_before_latest_;
      reads_before_latest_ = reads;
      cycle_ = cycle;
    }
  }

  // A command's completion handler ran, with the WSG 50 chunks read so far (the answer's chunk is
  // the latest). False when full: the caller hands it over at once.
  bool add(std::uint32_t id, bool ok, std::string_view message, std::uint64_t reads) noexcept {
    if (count_ == items_.size()) {
      return false;
    }
    Completion& c = items_[count_++];
    c.id = id;
    c.ok = ok;
    c.length = std::min(message.size(), c.message.size());
    std::copy_n(message.data(), c.length, c.message.data());
    if (reads > reads_before_latest_) {
      c.due =
          cycle_ + 2;  // read after the latest cycle began: the next cycle is the first after it
    } else {
      // Read before the latest cycle: that cycle was the first after it. (Read before the one
      // before that, i.e. the handler ran more than a cycle after its answer: handed over next,
      // counted.)
      c.due = cycle_ + 1;
      if (reads <= reads_before_previous_) {
        ++late_;
      }
    }
    return true;
  }

  // The completions due at `cycle` (after cycle_started), in the order they were added.
  template <class F>
  void take_due(std::uint64_t cycle, F&& hand_over) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < count_; ++i) {
      if (items_[i].due <= cycle) {
        hand_over(static_cast<const Completion&>(items_[i]));
      } else {
        items_[kept++] = items_[i];
      }
    }
    count_ = kept;
  }

  std::size_t pending() const noexcept { return count_; }
  // Completions whose handler ran more than a cycle after their answer was read (a replay may
  // then differ from the run).
  std::uint64_t late() const noexcept { return late_; }

 private:
  std::array<Completion, kCapacity> items_{};
  std::size_t count_ = 0;
  std::uint64_t cycle_ = 0;
  std::uint64_t reads_before_latest_ = 0;    // WSG 50 chunks read when cycle_ started
  std::uint64_t reads_before_previous_ = 0;  // ... when the cycle before it started
  std::uint64_t late_ = 0;
};

}  // namespace palpa::daemon
