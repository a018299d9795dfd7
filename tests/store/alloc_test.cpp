// append_sample and append_event run on the FRI cycle path: they must not allocate. Global operator
// new is replaced in this executable and counts the allocations made on the calling thread.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <new>

#include "daemon/store/store.hpp"

// The replacements pair malloc with free, which GCC cannot see through the inlined operators.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
thread_local bool counting = false;
thread_local std::size_t allocations = 0;
}  // namespace

void* operator new(std::size_t n) {
  if (counting) {
    ++allocations;
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) {
    return p;
  }
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace palpa::store {
namespace {

TEST(StoreAlloc, AppendingSamplesAndEventsAllocatesNothing) {
  const auto dir = std::filesystem::temp_directory_path() / ("palpa_store_alloc_" + std::to_string(::getpid()));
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
  counting = true;
  for (int i = 0; i < 2000; ++i) {
    s.t = 0.001 * i;
    e.t = s.t;
    accepted += (*store)->append_sample(*run, s) ? 1U : 0U;
    accepted += (*store)->append_event(*run, e) ? 1U : 0U;
  }
  counting = false;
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
