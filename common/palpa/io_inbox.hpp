// Jobs for palpad's io thread from its other threads (the exploration worker's answers, the
// configuration re-read), without a lock the two share. asio::post from another thread takes the
// io_context's scheduler mutex and wakes the io thread while still holding it; the io thread, at
// SCHED_FIFO, then preempts the poster, finds the mutex held and sleeps until the poster — at
// normal priority, behind every other runnable task — gets a CPU again to release it. With 50
// clients exporting, tools/bench/socket_load counted one such stall per export answer (median 0.7
// ms, up to 15 ms: FRI cycles missed; issue 16 item 5). Here a post is a lock-free push
// (mpsc_queue.hpp) and a write(2) to an eventfd the io thread waits on through its reactor; the
// jobs run on the io thread in the order each thread posted them. The API server's socket thread
// has one too (daemon/api_server.hpp): the io thread hands it answers the same way, without waiting
// for it.
//
// The io thread must not wait for itself: post from the io thread works but is needless there.
#pragma once

#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <functional>
#include <system_error>

#include "palpa/asio.hpp"
#include "palpa/mpsc_queue.hpp"

namespace palpa {

class IoInbox {
 public:
  // Throws std::system_error if the kernel refuses an eventfd (out of descriptors at start-up).
  explicit IoInbox(asio::io_context& io) : descriptor_(io, make_eventfd()) { wait(); }
  IoInbox(const IoInbox&) = delete;
  IoInbox& operator=(const IoInbox&) = delete;
  // Jobs never run are destroyed with the queue. Every thread that posts must be done by then.
  ~IoInbox() = default;

  // Any thread: `job` runs on the io thread.
  void post(std::function<void()> job) {
    jobs_.push(std::move(job));
    // After the push: the io thread that this write wakes sees the job (mpsc_queue.hpp). The
    // write fails only if the counter would overflow (2^64 − 2 unread wakes), which cannot be.
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = ::write(descriptor_.native_handle(), &one, sizeof one);
  }

  // The io thread, at shutdown: stops waiting, so that io_context::run() may end once the rest is
  // done; what is queued runs when the cancelled wait completes. Later posts do not run.
  void close() {
    closed_ = true;
    error_code ec;
    descriptor_.cancel(ec);
  }

 private:
  static int make_eventfd() {
    const int fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (fd < 0) {
      throw std::system_error(errno, std::generic_category(), "eventfd for the io inbox");
    }
    return fd;
  }

  void wait() {
    descriptor_.async_wait(asio::posix::stream_descriptor::wait_read,
                           [this](error_code ec) { on_ready(ec); });
  }

  void on_ready(error_code ec) {
    if (!ec && !closed_) {
      std::uint64_t count = 0;
      [[maybe_unused]] const auto n = ::read(descriptor_.native_handle(), &count, sizeof count);
      // Waiting again before draining: a post whose write comes after the read above either
      // is drained below or completes this new wait; none is left unseen.
      wait();
    }
    while (auto job = jobs_.try_pop()) {
      (*job)();
    }
  }

  MpscQueue<std::function<void()>> jobs_;
  asio::posix::stream_descriptor descriptor_;  // the eventfd; closed with it
  bool closed_ = false;                        // io thread only
};

}  // namespace palpa
