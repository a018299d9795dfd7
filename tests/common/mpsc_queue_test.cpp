// palpa::MpscQueue (common/palpa/mpsc_queue.hpp): FIFO for one producer, every item of several
// concurrent producers delivered once and in each producer's order, and what is left at the end
// freed (the sanitizer builds check the nodes).
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "palpa/mpsc_queue.hpp"

namespace {

TEST(MpscQueue, OneProducerIsFirstInFirstOut) {
  palpa::MpscQueue<std::string> q;
  EXPECT_FALSE(q.try_pop());
  for (int i = 0; i < 5; ++i) {
    q.push(std::to_string(i));
  }
  for (int i = 0; i < 5; ++i) {
    auto v = q.try_pop();
    ASSERT_TRUE(v);
    EXPECT_EQ(*v, std::to_string(i));
  }
  EXPECT_FALSE(q.try_pop());
  q.push("again");  // the queue works on after it ran empty
  EXPECT_EQ(q.try_pop().value_or(""), "again");
}

TEST(MpscQueue, ConcurrentProducersLoseAndReorderNothing) {
  constexpr int kProducers = 4;
  constexpr int kItems = 20000;
  palpa::MpscQueue<std::pair<int, int>> q;  // producer, sequence
  std::vector<std::thread> producers;
  for (int p = 0; p < kProducers; ++p) {
    producers.emplace_back([&q, p] {
      for (int i = 0; i < kItems; ++i) {
        q.push({p, i});
      }
    });
  }
  std::vector<int> next(kProducers, 0);
  int received = 0;
  bool in_order = true;
  while (received < kProducers * kItems) {
    if (auto v = q.try_pop()) {
      in_order = in_order && v->second == next[static_cast<std::size_t>(v->first)];
      next[static_cast<std::size_t>(v->first)] = v->second + 1;
      ++received;
    } else {
      std::this_thread::yield();
    }
  }
  for (auto& t : producers) {
    t.join();
  }
  EXPECT_TRUE(in_order);
  EXPECT_FALSE(q.try_pop());
  for (int p = 0; p < kProducers; ++p) {
    EXPECT_EQ(next[static_cast<std::size_t>(p)], kItems) << "producer " << p;
  }
}

TEST(MpscQueue, ItemsLeftAtTheEndAreDestroyed) {
  auto tracked = std::make_shared<int>(7);
  {
    palpa::MpscQueue<std::shared_ptr<int>> q;
    q.push(tracked);
    q.push(tracked);
    EXPECT_TRUE(q.try_pop());  // one popped, one left
    EXPECT_EQ(tracked.use_count(), 2);
  }
  EXPECT_EQ(tracked.use_count(), 1);
}

}  // namespace
