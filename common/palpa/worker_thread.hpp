// A job-queue worker thread: jobs posted from any thread run one at a time, in the order posted,
// on a thread that left real-time scheduling (leave_realtime.hpp). palpad runs there what must not
// delay the io_context thread that answers the FRI controller: estimation, the store's waits, the
// capture's closing. The destructor runs the jobs still queued, then joins.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>

#include "palpa/leave_realtime.hpp"

namespace palpa {

class WorkerThread {
 public:
  WorkerThread() : thread_([this] { run(); }) {}
  ~WorkerThread() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) {
      thread_.join();
    }
  }
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;

  void post(std::function<void()> job) {
    {
      std::lock_guard lock(mutex_);
      jobs_.push_back(std::move(job));
    }
    cv_.notify_all();
  }

  // Waits until every job posted so far has run (or `timeout` passed); true when they all have.
  template <class Rep, class Period>
  bool wait_idle(std::chrono::duration<Rep, Period> timeout) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [this] { return jobs_.empty(); });
  }

 private:
  void run() {
    leave_realtime();
    std::unique_lock lock(mutex_);
    for (;;) {
      cv_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
      if (jobs_.empty()) {
        return;
      }
      auto job = std::move(jobs_.front());
      lock.unlock();
      job();
      lock.lock();
      jobs_.pop_front();  // after it ran: wait_idle() also waits for the job in progress
      cv_.notify_all();
    }
  }

  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> jobs_;
  bool stop_ = false;
  std::thread thread_;  // last: starts once the members above exist
};

}  // namespace palpa
