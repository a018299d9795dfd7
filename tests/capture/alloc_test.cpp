// The recorder's tap runs on the FRI cycle path: it must not allocate. Global operator new is
// replaced in this executable and counts the allocations made on the calling thread.
#include <gtest/gtest.h>

#include <unistd.h>
#include "tests/common/counting_new.hpp"

#include <cstdlib>
#include <filesystem>
#include <new>
#include <vector>

#include "capture/recorder.hpp"

namespace palpa::capture {
namespace {

TEST(CaptureAlloc, TheTapAllocatesNothingAcceptedOrRefused) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("palpa_capture_alloc_" + std::to_string(::getpid()) + ".pcapng");
  RecorderOptions o;
  o.path = path;
  o.queue_slots = 64;
  o.links = {{Device::kFri, Link::kUdp, {{10, 0, 0, 1}, 30200}, {{10, 0, 0, 2}, 30200}},
             {Device::kWsg50, Link::kTcp, {{10, 0, 0, 1}, 40000}, {{10, 0, 0, 3}, 1000}}};
  auto rec = Recorder::open(o);
  ASSERT_TRUE(rec.ok());
  std::vector<std::uint8_t> bytes(3000, 0x5A);
  std::size_t accepted = 0;
  const std::uint64_t allocations_before = palpa::test::thread_allocations();
  for (int i = 0; i < 2000; ++i) {
    const Timestamp t{std::chrono::nanoseconds(i)};
    accepted +=
        (*rec)->record(Device::kFri, Direction::kFromDevice, t, {bytes.data(), 1500}) ? 1U : 0U;
    accepted += (*rec)->record(Device::kWsg50, Direction::kToDevice, t, bytes) ? 1U : 0U;
  }
  const std::uint64_t allocations = palpa::test::thread_allocations() - allocations_before;
  EXPECT_EQ(allocations, 0U);
  ASSERT_TRUE((*rec)->close().ok());
  const RecorderStats st = (*rec)->stats();
  EXPECT_EQ(st.records, accepted);
  EXPECT_EQ(st.records + st.dropped_queue_full, 4000U);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace palpa::capture
