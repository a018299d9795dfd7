// The fingertip's frame-boundary detector (drivers/tactile/frame_boundary.hpp): which chunks palpad
// writes start a frame or a handshake (§2.3).
#include "drivers/tactile/frame_boundary.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace {

using palpa::tactile::request_kind;
using palpa::tactile::RequestKind;
using Bytes = std::vector<std::uint8_t>;

TEST(TactileFrameBoundary, RequestsAreTold) {
  EXPECT_EQ(request_kind(Bytes{'a'}), RequestKind::kFrame);
  EXPECT_EQ(request_kind(Bytes{'z'}), RequestKind::kHandshake);
  EXPECT_EQ(request_kind(Bytes{'x'}), RequestKind::kNone);
  EXPECT_EQ(request_kind(Bytes{}), RequestKind::kNone);
}

}  // namespace
