// palpa::IoInbox (common/palpa/io_inbox.hpp): jobs posted from other threads run on the thread
// that runs the io_context, each thread's in the order it posted them, none lost; close() lets
// io_context::run() end, after the jobs already queued have run.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "palpa/io_inbox.hpp"

namespace {

TEST(IoInbox, PostsFromOtherThreadsRunOnTheIoThreadInTheirOrder) {
  constexpr int kThreads = 3;
  constexpr int kJobs = 5000;
  palpa::asio::io_context io;
  palpa::IoInbox inbox(io);
  std::vector<int> next(kThreads, 0);  // touched on the io thread only
  bool in_order = true;
  bool on_io_thread = true;
  int ran = 0;
  std::thread::id io_thread;
  std::vector<std::thread> posters;
  for (int t = 0; t < kThreads; ++t) {
    posters.emplace_back([&, t] {
      for (int i = 0; i < kJobs; ++i) {
        inbox.post([&, t, i] {
          on_io_thread = on_io_thread && std::this_thread::get_id() == io_thread;
          in_order = in_order && next[static_cast<std::size_t>(t)] == i;
          next[static_cast<std::size_t>(t)] = i + 1;
          if (++ran == kThreads * kJobs) {
            inbox.close();
          }
        });
      }
    });
  }
  std::thread runner([&] {
    io_thread = std::this_thread::get_id();
    io.run();  // ends once close() has cancelled the inbox's wait
  });
  // io_thread is set before the first job can run: the jobs run inside io.run() on `runner`.
  for (auto& p : posters) {
    p.join();
  }
  runner.join();
  EXPECT_EQ(ran, kThreads * kJobs);
  EXPECT_TRUE(in_order);
  EXPECT_TRUE(on_io_thread);
}

TEST(IoInbox, CloseRunsWhatIsQueuedAndLetsRunEnd) {
  palpa::asio::io_context io;
  palpa::IoInbox inbox(io);
  int ran = 0;
  inbox.post([&] { ++ran; });
  inbox.post([&] { ++ran; });
  inbox.close();
  io.run();  // would not return while the inbox still waited
  EXPECT_EQ(ran, 2);
}

}  // namespace
