// The run capture's gate (capture/gate.hpp): which bytes of a WSG 50 or fingertip stream
// go into a run's capture — the connection prologue, then the run from a frame boundary on.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "capture/gate.hpp"
#include "drivers/wsg50/frame.hpp"

namespace {

using palpa::capture::CaptureGate;
using palpa::capture::Device;
using palpa::capture::Direction;
using palpa::capture::GateKind;
using palpa::capture::Timestamp;
using Bytes = std::vector<std::uint8_t>;

Bytes seen(CaptureGate& g, Direction d, const Bytes& b, int t = 0) {
  const auto out = g.observe(d, Timestamp(std::chrono::nanoseconds(t)), b);
  return {out.begin(), out.end()};
}

Bytes prologue(const CaptureGate& g, Direction d) {
  Bytes all;
  for (const auto& e : g.prologue()) {
    if (e.direction == d) {
      const auto b = g.bytes(e);
      all.insert(all.end(), b.begin(), b.end());
    }
  }
  return all;
}

Bytes cat(const Bytes& a, const Bytes& b) {
  Bytes r = a;
  r.insert(r.end(), b.begin(), b.end());
  return r;
}

// Width auto-update (0x43) frames of §1.3, 14 bytes each.
const Bytes kUpdate1 = palpa::wsg50::encode_frame(0x43, Bytes{0, 0, 1, 2, 3, 4});
const Bytes kUpdate2 = palpa::wsg50::encode_frame(0x43, Bytes{0, 0, 5, 6, 7, 8});
const Bytes kHoming = palpa::wsg50::encode_frame(0x20, Bytes{0});
const Bytes kHomed = palpa::wsg50::encode_frame(0x20, Bytes{0, 0});

TEST(CaptureGate, Wsg50PrologueRunsFromTheConnectionToTheFrameBoundaryAfterHoming) {
  CaptureGate g(Device::kWsg50, GateKind::kWsg50);
  EXPECT_TRUE(seen(g, Direction::kToDevice, kHoming).empty());  // no run: nothing for the capture
  // The homing answer and half of the next update in one read; the cell learns "homed" after it.
  const Bytes first = cat(kHomed, Bytes(kUpdate1.begin(), kUpdate1.begin() + 5));
  seen(g, Direction::kFromDevice, first);
  g.session_ready();
  EXPECT_FALSE(g.prologue_complete());  // in the middle of a frame
  seen(g, Direction::kFromDevice, cat(Bytes(kUpdate1.begin() + 5, kUpdate1.end()), kUpdate2));
  EXPECT_TRUE(g.prologue_complete());
  EXPECT_EQ(prologue(g, Direction::kToDevice), kHoming);
  EXPECT_EQ(prologue(g, Direction::kFromDevice), cat(kHomed, kUpdate1));  // up to the boundary
  seen(g, Direction::kFromDevice, kUpdate2);
  EXPECT_EQ(prologue(g, Direction::kFromDevice), cat(kHomed, kUpdate1));
  g.connection_lost();
  EXPECT_TRUE(g.prologue().empty());
  EXPECT_FALSE(g.prologue_complete());
}

TEST(CaptureGate, Wsg50RunStartsAtTheFirstFrameBoundaryOfEachDirection) {
  CaptureGate g(Device::kWsg50, GateKind::kWsg50);
  seen(g, Direction::kFromDevice, Bytes(kUpdate1.begin(), kUpdate1.begin() + 9));
  g.arm();
  // The rest of the frame that began before the run is not the run's; the next frame is.
  EXPECT_EQ(
      seen(g, Direction::kFromDevice, cat(Bytes(kUpdate1.begin() + 9, kUpdate1.end()), kUpdate2)),
      kUpdate2);
  EXPECT_EQ(seen(g, Direction::kFromDevice, kUpdate1), kUpdate1);
  EXPECT_EQ(seen(g, Direction::kToDevice, kHoming), kHoming);
  g.disarm();
  EXPECT_TRUE(seen(g, Direction::kFromDevice, kUpdate1).empty());
}

TEST(CaptureGate, FingertipPrologueIsTheLastHandshakeAndTheRunStartsWithARequest) {
  CaptureGate g(Device::kFinger1, GateKind::kFinger);
  const Bytes z{'z'}, x{'x'}, a{'a'}, frame(50, 0x07);
  seen(g, Direction::kToDevice, z);
  seen(g, Direction::kFromDevice, x);
  seen(g, Direction::kToDevice, a);
  seen(g, Direction::kFromDevice, frame);
  EXPECT_TRUE(g.prologue_complete());
  EXPECT_EQ(prologue(g, Direction::kToDevice), z);
  EXPECT_EQ(prologue(g, Direction::kFromDevice), x);
  // A recovery handshake starts the prologue over.
  seen(g, Direction::kToDevice, z);
  seen(g, Direction::kFromDevice, Bytes{'x'});
  EXPECT_EQ(g.prologue().size(), 2u);
  seen(g, Direction::kToDevice, a);
  // The run: from the next request on, the bias restart on the same request.
  g.arm();
  g.arm_request();
  EXPECT_TRUE(
      seen(g, Direction::kFromDevice, frame).empty());  // the answer to a request before the run
  EXPECT_FALSE(g.take_request_started());
  EXPECT_EQ(seen(g, Direction::kToDevice, a), a);
  EXPECT_TRUE(g.take_request_started());
  EXPECT_FALSE(g.take_request_started());
  EXPECT_EQ(seen(g, Direction::kFromDevice, frame), frame);
}

}  // namespace
