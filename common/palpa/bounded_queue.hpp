// A bounded multi-producer, single-consumer queue of preallocated slots (D. Vyukov's bounded
// queue): a push is a few atomic operations on memory allocated at construction, so the FRI cycle
// path can hand data to a writer thread without allocating, locking or making a system call. A full
// queue makes the push fail at once; the caller counts it. The store and the capture recorder use
// it.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>

namespace palpa {

template <class T>
class BoundedQueue {
 public:
  // capacity is rounded up to a power of two (at least 2).
  explicit BoundedQueue(std::size_t capacity)
      : mask_(round_up(capacity) - 1), cells_(new Cell[mask_ + 1]) {
    for (std::size_t i = 0; i <= mask_; ++i) {
      cells_[i].sequence.store(i, std::memory_order_relaxed);
    }
  }
  BoundedQueue(const BoundedQueue&) = delete;
  BoundedQueue& operator=(const BoundedQueue&) = delete;

  std::size_t capacity() const noexcept { return mask_ + 1; }

  // Claims a slot, lets fill(T&) write into it in place, publishes it. False when full.
  template <class Fill>
  bool try_push(Fill&& fill) noexcept {
    std::size_t pos = enqueue_pos_.load(std::memory_order_relaxed);
    Cell* cell = nullptr;
    for (;;) {
      cell = &cells_[pos & mask_];
      const std::size_t seq = cell->sequence.load(std::memory_order_acquire);
      const auto diff = static_cast<std::intptr_t>(seq) - static_cast<std::intptr_t>(pos);
      if (diff == 0) {
        if (enqueue_pos_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
          break;
        }
      } else if (diff < 0) {
        return false;  // the consumer has not freed this slot yet: full
      } else {
        pos = enqueue_pos_.load(std::memory_order_relaxed);
      }
    }
    fill(cell->value);
    cell->sequence.store(pos + 1, std::memory_order_release);
    return true;
  }

  // Consumer only: lets consume(T&) read the oldest slot in place. False when empty.
  template <class Consume>
  bool try_pop(Consume&& consume) {
    const std::size_t pos = dequeue_pos_;
    Cell& cell = cells_[pos & mask_];
    const std::size_t seq = cell.sequence.load(std::memory_order_acquire);
    if (static_cast<std::intptr_t>(seq) - static_cast<std::intptr_t>(pos + 1) < 0) {
      return false;
    }
    consume(cell.value);
    dequeue_pos_ = pos + 1;
    cell.sequence.store(pos + mask_ + 1, std::memory_order_release);
    return true;
  }

 private:
  struct Cell {
    std::atomic<std::size_t> sequence{0};
    T value{};
  };

  static std::size_t round_up(std::size_t n) {
    std::size_t p = 2;
    while (p < n) {
      p <<= 1;
    }
    return p;
  }

  const std::size_t mask_;
  std::unique_ptr<Cell[]> cells_;
  alignas(64) std::atomic<std::size_t> enqueue_pos_{0};
  alignas(64) std::size_t dequeue_pos_ = 0;
};

}  // namespace palpa
