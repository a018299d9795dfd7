// append_sample and append_event run on the FRI cycle path: they must not allocate. Global operator
// new is replaced in this executable and counts the allocations made on the calling thread.
#include <gtest/gtest.h>

#include <unistd.h>
#include "tests/common/counting_new.hpp"

#include <cstdlib>
#include <filesystem>
#include <new>

#include "store/store.hpp"

namespace palpa::store {
namespace {

TEST(StoreAlloc, AppendingSamplesAndEventsAllocatesNothing) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("palpa_store_alloc_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  StoreOptions options;
  options.queue_capacity = 256;
  auto store = Store::open(dir / "palpa.db", options);
  ASSERT_TRUE(store.ok()) << store.error().message;
  auto run = (*store)->begin_run(RunStart{"alloc", "cfg", "", {}});
  ASSERT_TRUE(run.ok());
  estimation::Sample s;
  s.phase = estimation::Phase::kRotate;
  s.rotation = Eigen::Matrix3d::Identity();
  s.q = Eigen::Matrix<double, 7, 1>::Zero();
  s.grip = 5.0;
  estimation::Event e;
  e.kind = estimation::EventKind::kAbort;
  e.reason = std::string(300, 'r');  // longer than kMaxReasonBytes: cut, not allocated
  std::size_t accepted = 0;
  const std::uint64_t allocations_before = palpa::test::thread_allocations();
  for (int i = 0; i < 2000; ++i) {
    s.t = 0.001 * i;
    e.t = s.t;
    accepted += (*store)->append_sample(*run, s) ? 1U : 0U;
    accepted += (*store)->append_event(*run, e) ? 1U : 0U;
  }
  const std::uint64_t allocations = palpa::test::thread_allocations() - allocations_before;
  EXPECT_EQ(allocations, 0U);
  ASSERT_TRUE((*store)->flush().ok());
  const StoreStats st = (*store)->stats();
  EXPECT_EQ(st.appended, accepted);
  EXPECT_EQ(st.appended + st.dropped_queue_full, 4000U);
  EXPECT_EQ(st.written, accepted);
  store->reset();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace palpa::store
