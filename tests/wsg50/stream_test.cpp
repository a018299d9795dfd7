// The stream parser against split, concatenated, corrupt and truncated input (protocols.md §1.1,
// §1.2).
#include <gtest/gtest.h>

#include "drivers/wsg50/frame.hpp"
#include "drivers/wsg50/messages.hpp"

namespace palpa::wsg50 {
namespace {

using Bytes8 = std::vector<std::uint8_t>;

const Bytes8 kHoming = {0xAA, 0xAA, 0xAA, 0x20, 0x01, 0x00, 0x00, 0x8F, 0x83};
const Bytes8 kWidth = {0xAA, 0xAA, 0xAA, 0x43, 0x06, 0x00, 0x00,
                       0x00, 0x00, 0x00, 0x48, 0x42, 0x62, 0xFF};
const Bytes8 kStop = {0xAA, 0xAA, 0xAA, 0x22, 0x00, 0x00, 0x0E, 0x76};

// Everything the parser yields for the input fed in one go.
std::vector<Result<Frame, StreamError>> drain(StreamParser& p) {
  std::vector<Result<Frame, StreamError>> out;
  while (auto r = p.next()) {
    out.push_back(std::move(*r));
  }
  return out;
}

Bytes8 cat(std::initializer_list<Bytes8> parts) {
  Bytes8 out;
  for (const auto& p : parts) {
    out.insert(out.end(), p.begin(), p.end());
  }
  return out;
}

TEST(Wsg50Stream, FrameSplitAtEveryByteBoundary) {
  for (std::size_t cut = 1; cut < kWidth.size(); ++cut) {
    StreamParser p;
    p.feed(std::span(kWidth).first(cut));
    EXPECT_TRUE(drain(p).empty()) << cut;
    p.feed(std::span(kWidth).subspan(cut));
    auto out = drain(p);
    ASSERT_EQ(out.size(), 1U) << cut;
    ASSERT_TRUE(out[0].ok());
    EXPECT_EQ(out[0]->id, 0x43);
    EXPECT_EQ(out[0]->payload, Bytes8(kWidth.begin() + 6, kWidth.end() - 2));
  }
}

TEST(Wsg50Stream, FedOneByteAtATime) {
  const Bytes8 all = cat({kHoming, kWidth, kStop});
  StreamParser p;
  std::vector<std::uint8_t> ids;
  for (const auto b : all) {
    p.feed(std::span(&b, 1));
    for (auto& r : drain(p)) {
      ASSERT_TRUE(r.ok());
      ids.push_back(r->id);
    }
  }
  EXPECT_EQ(ids, (std::vector<std::uint8_t>{0x20, 0x43, 0x22}));
  EXPECT_EQ(p.buffered(), 0U);
}

TEST(Wsg50Stream, SeveralFramesInOneRead) {
  StreamParser p;
  p.feed(cat({kHoming, kWidth, kStop, kHoming}));
  auto out = drain(p);
  ASSERT_EQ(out.size(), 4U);
  EXPECT_EQ(out[0]->id, 0x20);
  EXPECT_EQ(out[1]->id, 0x43);
  EXPECT_EQ(out[2]->id, 0x22);
  EXPECT_EQ(out[3]->id, 0x20);
  EXPECT_EQ(p.stats().frames, 4U);
  EXPECT_EQ(p.stats().skipped_bytes, 0U);
}

TEST(Wsg50Stream, GarbageBeforeAFrameIsSkippedAndCounted) {
  StreamParser p;
  const Bytes8 garbage = {0x00, 0xAA, 0x13, 0xAA, 0xAA, 0x55, 0xFF};
  p.feed(cat({garbage, kHoming}));
  auto out = drain(p);
  ASSERT_EQ(out.size(), 1U);
  ASSERT_TRUE(out[0].ok());
  EXPECT_EQ(*out[0], (Frame{0x20, {0x00}}));
  EXPECT_EQ(p.stats().skipped_bytes, garbage.size());
}

TEST(Wsg50Stream, ExtraPreambleBytesAreSkipped) {
  StreamParser p;
  p.feed(cat({{0xAA, 0xAA}, kStop}));  // five AA in a row
  auto out = drain(p);
  ASSERT_EQ(out.size(), 1U);
  ASSERT_TRUE(out[0].ok());
  EXPECT_EQ(out[0]->id, 0x22);
  EXPECT_EQ(p.stats().skipped_bytes, 2U);
}

TEST(Wsg50Stream, BadCrcIsReportedWithItsIdAndTheNextFrameStillParses) {
  Bytes8 bad = kWidth;
  bad[10] ^= 0x01;  // one payload bit
  StreamParser p;
  p.feed(cat({bad, kStop}));
  auto out = drain(p);
  ASSERT_EQ(out.size(), 2U);
  ASSERT_FALSE(out[0].ok());
  EXPECT_EQ(out[0].error().code, StreamErrc::kBadCrc);
  EXPECT_EQ(out[0].error().id, 0x43);
  EXPECT_EQ(out[0].error().length, 6U);
  ASSERT_TRUE(out[1].ok());
  EXPECT_EQ(out[1]->id, 0x22);
  EXPECT_EQ(p.stats().bad_crc, 1U);
}

TEST(Wsg50Stream, FrameHiddenInsideACorruptOneIsFound) {
  // A header whose length swallows the next frame: CRC fails, the parser resyncs inside it.
  Bytes8 bytes = {0xAA, 0xAA, 0xAA, 0x43, 0x08, 0x00};
  bytes = cat({bytes, kStop, {0x00, 0x00}});
  StreamParser p;
  p.feed(bytes);
  auto out = drain(p);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_FALSE(out[0].ok());
  ASSERT_TRUE(out[1].ok());
  EXPECT_EQ(out[1]->id, 0x22);
}

TEST(Wsg50Stream, OversizeLengthIsRejectedWithoutWaitingForThePayload) {
  StreamParser p(64);
  // Length 0x1000 > 64: rejected as soon as the six header bytes are in.
  p.feed(Bytes8{0xAA, 0xAA, 0xAA, 0x43, 0x00, 0x10});
  auto out = drain(p);
  ASSERT_EQ(out.size(), 1U);
  ASSERT_FALSE(out[0].ok());
  EXPECT_EQ(out[0].error().code, StreamErrc::kOversizeLength);
  EXPECT_EQ(out[0].error().length, 0x1000U);
  EXPECT_LE(p.buffered(), 5U);
  // The stream goes on.
  p.feed(kStop);
  out = drain(p);
  ASSERT_EQ(out.size(), 1U);
  ASSERT_TRUE(out[0].ok());
  EXPECT_EQ(out[0]->id, 0x22);
}

TEST(Wsg50Stream, LengthAtTheMaximumIsAccepted) {
  const Bytes8 payload(64, 0x5A);
  StreamParser p(64);
  p.feed(encode_frame(0x06, payload));
  auto out = drain(p);
  ASSERT_EQ(out.size(), 1U);
  ASSERT_TRUE(out[0].ok());
  EXPECT_EQ(out[0]->payload, payload);
}

TEST(Wsg50Stream, UnknownIdIsAFrameTheMessageLayerRejects) {
  const Bytes8 unknown = encode_frame(0x99, Bytes8{0x00, 0x00});
  StreamParser p;
  p.feed(unknown);
  auto out = drain(p);
  ASSERT_EQ(out.size(), 1U);
  ASSERT_TRUE(out[0].ok());
  EXPECT_EQ(out[0]->id, 0x99);
  auto r = decode_response(*out[0]);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, CodecErrc::kUnknownCommand);
  auto q = decode_request(*out[0]);
  ASSERT_FALSE(q.ok());
  EXPECT_EQ(q.error().status(), StatusCode::kCmdUnknown);
}

TEST(Wsg50Stream, TruncatedFinalFrameIsReportedAtTheEnd) {
  StreamParser p;
  p.feed(cat({kHoming, Bytes8(kWidth.begin(), kWidth.begin() + 9)}));
  auto out = drain(p);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0]->id, 0x20);
  auto end = p.finish();
  ASSERT_TRUE(end.has_value());
  EXPECT_EQ(end->code, StreamErrc::kTruncated);
  EXPECT_EQ(end->id, 0x43);
  EXPECT_EQ(end->length, 9U);
  EXPECT_EQ(p.buffered(), 0U);
  EXPECT_FALSE(p.finish().has_value());
}

TEST(Wsg50Stream, DecodeFrameWantsExactlyOneFrame) {
  EXPECT_TRUE(decode_frame(kStop).ok());
  auto two = decode_frame(cat({kStop, kStop}));
  ASSERT_FALSE(two.ok());
  EXPECT_EQ(two.error().code, StreamErrc::kNotOneFrame);
  auto part = decode_frame(Bytes8(kStop.begin(), kStop.end() - 1));
  ASSERT_FALSE(part.ok());
  EXPECT_EQ(part.error().code, StreamErrc::kTruncated);
}

}  // namespace
}  // namespace palpa::wsg50
