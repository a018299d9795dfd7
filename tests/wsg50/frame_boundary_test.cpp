// The WSG 50 frame-boundary detector (drivers/wsg50/frame_boundary.hpp) a capture starts a run on.
#include "drivers/wsg50/frame_boundary.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <span>
#include <vector>

#include "drivers/wsg50/frame.hpp"

namespace {

using palpa::wsg50::FramePosition;
using palpa::wsg50::scan_frame_boundaries;
using Bytes = std::vector<std::uint8_t>;

// A width auto-update (0x43, §1.3): 14 bytes.
const Bytes kUpdate = palpa::wsg50::encode_frame(0x43, Bytes{0, 0, 1, 2, 3, 4});

TEST(Wsg50FrameBoundary, AWholeFrameStartsAndEndsOnABoundary) {
  const auto scan = scan_frame_boundaries({}, kUpdate);
  EXPECT_EQ(scan.first, 0u);
  EXPECT_TRUE(scan.end.at_boundary());
}

TEST(Wsg50FrameBoundary, AFrameSplitAcrossChunksIsFollowed) {
  const std::span<const std::uint8_t> all(kUpdate);
  FramePosition p;
  // Within the header, the length and the payload: no boundary until the frame is whole.
  for (const std::size_t cut : {2u, 5u, 9u}) {
    p = {};
    const auto head = scan_frame_boundaries(p, all.first(cut));
    EXPECT_EQ(head.first, 0u) << cut;
    EXPECT_FALSE(head.end.at_boundary()) << cut;
    Bytes rest(all.begin() + static_cast<std::ptrdiff_t>(cut), all.end());
    rest.insert(rest.end(), kUpdate.begin(), kUpdate.end());
    const auto tail = scan_frame_boundaries(head.end, rest);
    EXPECT_EQ(tail.first, kUpdate.size() - cut) << cut;  // where the next frame begins
    EXPECT_TRUE(tail.end.at_boundary()) << cut;
  }
}

TEST(Wsg50FrameBoundary, TheEndOfAChunkCanBeItsOnlyBoundary) {
  const std::span<const std::uint8_t> all(kUpdate);
  const auto head = scan_frame_boundaries({}, all.first(4));
  const auto tail = scan_frame_boundaries(head.end, all.subspan(4));
  EXPECT_EQ(tail.first, kUpdate.size() - 4);
  const auto none = scan_frame_boundaries(head.end, all.subspan(4, 3));
  EXPECT_FALSE(none.first.has_value());
}

TEST(Wsg50FrameBoundary, BytesOutsideAFrameAreBetweenFrames) {
  Bytes garbage{0x01, 0xAA, 0x02};
  const auto scan = scan_frame_boundaries({}, garbage);
  EXPECT_EQ(scan.first, 0u);
  EXPECT_TRUE(scan.end.at_boundary());  // a lone AA is not a preamble
}

}  // namespace
