// palpa::WorkerThread (common/palpa/worker_thread.hpp): jobs run in order, off the posting thread;
// wait_idle() waits for the job in progress too; the destructor runs what is still queued.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "palpa/worker_thread.hpp"

namespace {

TEST(WorkerThread, RunsJobsInOrderOnItsOwnThread) {
  std::vector<int> order;
  std::thread::id ran_on;
  {
    palpa::WorkerThread worker;
    for (int i = 0; i < 100; ++i) {
      worker.post([&order, &ran_on, i] {
        order.push_back(i);
        ran_on = std::this_thread::get_id();
      });
    }
    EXPECT_TRUE(worker.wait_idle(std::chrono::seconds(10)));
    ASSERT_EQ(order.size(), 100u);
  }
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(order[static_cast<std::size_t>(i)], i);
  }
  EXPECT_NE(ran_on, std::this_thread::get_id());
}

TEST(WorkerThread, WaitIdleWaitsForTheJobInProgress) {
  palpa::WorkerThread worker;
  std::atomic<bool> done{false};
  worker.post([&done] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    done = true;
  });
  EXPECT_TRUE(worker.wait_idle(std::chrono::seconds(10)));
  EXPECT_TRUE(done);
}

TEST(WorkerThread, WaitIdleGivesUpAfterItsTimeout) {
  palpa::WorkerThread worker;
  std::atomic<bool> release{false};
  worker.post([&release] {
    while (!release) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  EXPECT_FALSE(worker.wait_idle(std::chrono::milliseconds(20)));
  release = true;
  EXPECT_TRUE(worker.wait_idle(std::chrono::seconds(10)));
}

TEST(WorkerThread, DestructorRunsTheQueuedJobs) {
  std::atomic<int> ran{0};
  {
    palpa::WorkerThread worker;
    worker.post([] { std::this_thread::sleep_for(std::chrono::milliseconds(20)); });
    for (int i = 0; i < 10; ++i) {
      worker.post([&ran] { ++ran; });
    }
  }
  EXPECT_EQ(ran, 10);
}

}  // namespace
