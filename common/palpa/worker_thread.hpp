// A job-queue worker thread: jobs posted from any thread run one at a time, in the order posted,
// on a thread that left real-time scheduling (leave_realtime.hpp). palpad runs there what must not
// delay the io_context thread that answers the FRI controller: estimation, the store's waits, the
// capture's closing. The destructor runs the jobs still queued, then joins.
//
// Posting takes no lock the worker holds: the io thread posts at SCHED_FIFO, and a mutex shared
// with this thread, at normal priority, would stall it whenever the worker is preempted while
// holding it (a priority inversion; io_inbox.hpp has the measurement). The queue is lock-free
// (mpsc_queue.hpp) and the wake a POSIX semaphore, whose sem_post is an atomic increment and, if
// the worker sleeps, a futex wake.
#pragma once

#include <semaphore.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>

#include "palpa/leave_realtime.hpp"
#include "palpa/mpsc_queue.hpp"

namespace palpa {

class WorkerThread {
 public:
  WorkerThread() : thread_([this] { run(); }) {}
  ~WorkerThread() {
    stop_.store(true, std::memory_order_release);
    wake_.post();
    if (thread_.joinable()) {
      thread_.join();
    }
  }
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;

  void post(std::function<void()> job) {
    jobs_.push(std::move(job));
    wake_.post();  // after the push (mpsc_queue.hpp)
  }

  // Waits until every job posted so far has run (or `timeout` passed); true when they all have.
  // A marker job posted behind them says so; the mutex here is the waiter's and the marker's only.
  template <class Rep, class Period>
  bool wait_idle(std::chrono::duration<Rep, Period> timeout) {
    struct Done {
      std::mutex mutex;
      std::condition_variable cv;
      bool done = false;
    };
    auto done = std::make_shared<Done>();
    post([done] {
      {
        std::lock_guard lock(done->mutex);
        done->done = true;
      }
      done->cv.notify_all();
    });
    std::unique_lock lock(done->mutex);
    return done->cv.wait_for(lock, timeout, [&] { return done->done; });
  }

 private:
  class Semaphore {
   public:
    Semaphore() { sem_init(&sem_, 0, 0); }
    ~Semaphore() { sem_destroy(&sem_); }
    Semaphore(const Semaphore&) = delete;
    Semaphore& operator=(const Semaphore&) = delete;
    void post() { sem_post(&sem_); }
    void wait() {
      while (sem_wait(&sem_) != 0 && errno == EINTR) {
      }
    }

   private:
    sem_t sem_{};
  };

  void run() {
    leave_realtime();
    for (;;) {
      while (auto job = jobs_.try_pop()) {
        (*job)();
      }
      if (stop_.load(std::memory_order_acquire)) {
        // Every post came before the destructor: what is left is linked and runs now.
        while (auto job = jobs_.try_pop()) {
          (*job)();
        }
        return;
      }
      wake_.wait();
    }
  }

  MpscQueue<std::function<void()>> jobs_;
  Semaphore wake_;
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: starts once the members above exist
};

}  // namespace palpa
