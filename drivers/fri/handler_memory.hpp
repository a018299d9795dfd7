// Fixed storage for the one outstanding asynchronous receive of a session, so that re-arming the
// receive in every cycle does not allocate (the pattern of Asio's "allocation" example). Asio frees
// an operation's memory before it calls the handler, so the handler can re-arm into the same block.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>

namespace palpa::fri {

class HandlerMemory {
 public:
  HandlerMemory() = default;
  HandlerMemory(const HandlerMemory&) = delete;
  HandlerMemory& operator=(const HandlerMemory&) = delete;

  void* allocate(std::size_t size) {
    if (!in_use_ && size <= sizeof(storage_)) {
      in_use_ = true;
      return storage_;
    }
    ++fallback_allocations_;  // a second outstanding operation or an oversized one: counted, still
                              // served
    return ::operator new(size);
  }

  void deallocate(void* p) noexcept {
    if (p == storage_) {
      in_use_ = false;
    } else {
      ::operator delete(p);
    }
  }

  std::uint64_t fallback_allocations() const noexcept { return fallback_allocations_; }

 private:
  alignas(std::max_align_t) std::byte storage_[1024];
  bool in_use_ = false;
  std::uint64_t fallback_allocations_ = 0;
};

template <class T>
class HandlerAllocator {
 public:
  using value_type = T;

  explicit HandlerAllocator(HandlerMemory& memory) noexcept : memory_(&memory) {}
  template <class U>
  HandlerAllocator(const HandlerAllocator<U>& other) noexcept : memory_(other.memory_) {}  // NOLINT

  T* allocate(std::size_t n) const { return static_cast<T*>(memory_->allocate(sizeof(T) * n)); }
  void deallocate(T* p, std::size_t) const noexcept { memory_->deallocate(p); }

  template <class U>
  bool operator==(const HandlerAllocator<U>& other) const noexcept {
    return memory_ == other.memory_;
  }
  template <class U>
  bool operator!=(const HandlerAllocator<U>& other) const noexcept {
    return memory_ != other.memory_;
  }

 private:
  template <class U>
  friend class HandlerAllocator;
  HandlerMemory* memory_;
};

}  // namespace palpa::fri
