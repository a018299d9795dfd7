// An unbounded multi-producer, single-consumer queue without a lock (D. Vyukov's node-based MPSC
// queue): a push allocates its node and makes one atomic exchange and one store; the consumer pops
// without any atomic read-modify-write. It carries jobs between palpad's real-time io thread and
// its other threads, where a shared mutex would invert priorities: a thread at normal priority
// preempted while holding the lock stalls the SCHED_FIFO thread that waits for it, for as long as
// the scheduler gives the holder no CPU (measured by tools/bench/socket_load as milliseconds,
// issue 16 item 5). BoundedQueue is the allocation-free, fixed-size sibling for the cycle path.
//
// A push is visible to the consumer once its second step (linking the node) is done; a producer
// preempted between the two steps hides it and every later push until it resumes, so try_pop may
// report empty while a push is in progress. Callers therefore wake the consumer after the push has
// returned (io_inbox.hpp, worker_thread.hpp), which makes every item reach it.
#pragma once

#include <atomic>
#include <optional>
#include <utility>

namespace palpa {

template <class T>
class MpscQueue {
 public:
  MpscQueue() : head_(&sentinel_), tail_(&sentinel_) {}
  ~MpscQueue() {
    while (try_pop()) {
    }
    if (tail_ != &sentinel_) {
      delete tail_;  // the last popped node, the sentinel since
    }
  }
  MpscQueue(const MpscQueue&) = delete;
  MpscQueue& operator=(const MpscQueue&) = delete;

  // Any thread.
  void push(T value) {
    Node* node = new Node(std::move(value));
    Node* prev = head_.exchange(node, std::memory_order_acq_rel);
    prev->next.store(node, std::memory_order_release);
  }

  // The one consumer thread: the oldest item, or nothing when empty (or when the oldest push is
  // still in progress, see above).
  std::optional<T> try_pop() {
    Node* tail = tail_;
    Node* next = tail->next.load(std::memory_order_acquire);
    if (next == nullptr) {
      return std::nullopt;
    }
    // `next` becomes the new sentinel: its value moves out, the old sentinel (or a real node
    // already emptied) is freed.
    std::optional<T> value(std::move(*next->value));
    next->value.reset();
    tail_ = next;
    if (tail != &sentinel_) {
      delete tail;
    }
    return value;
  }

 private:
  struct Node {
    explicit Node(T v) : value(std::move(v)) {}
    Node() = default;
    std::optional<T> value;
    std::atomic<Node*> next{nullptr};
  };

  Node sentinel_;
  alignas(64) std::atomic<Node*> head_;  // producers: the newest node
  alignas(64) Node* tail_;               // consumer: the node whose successor is the oldest item
};

}  // namespace palpa
