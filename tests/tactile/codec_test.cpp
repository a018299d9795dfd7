// drivers/tactile/frame_codec: exact bytes ↔ counts ↔ volts (protocols.md §2.3–§2.5).
#include "drivers/tactile/frame_codec.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

namespace {

using namespace palpa::tactile;

// Slot k holds count 100·k + 7 (slot 24: 2407 = 0x967), little-endian, high nibble zero.
Frame ramp_frame() {
  Frame f{};
  for (std::size_t k = 0; k < kTaxelCount; ++k) {
    const unsigned c = 100U * static_cast<unsigned>(k) + 7U;
    f[2 * k] = static_cast<std::uint8_t>(c & 0xFF);
    f[2 * k + 1] = static_cast<std::uint8_t>(c >> 8);
  }
  return f;
}

TEST(TactileCodec, DecodesLittleEndianTwelveBitSlots) {
  const Frame f = ramp_frame();
  // Spot-check the bytes the arithmetic above produces: slot 0 = 7, slot 3 = 307 = 0x133,
  // slot 24 = 2407 = 0x967.
  EXPECT_EQ(f[0], 0x07);
  EXPECT_EQ(f[1], 0x00);
  EXPECT_EQ(f[6], 0x33);
  EXPECT_EQ(f[7], 0x01);
  EXPECT_EQ(f[48], 0x67);
  EXPECT_EQ(f[49], 0x09);
  auto counts = decode_frame(f);
  ASSERT_TRUE(counts.ok()) << describe(counts.error());
  for (std::size_t k = 0; k < kTaxelCount; ++k) {
    EXPECT_EQ((*counts)[k], 100 * k + 7) << "slot " << k;
  }
}

TEST(TactileCodec, ExtremesOfTheRange) {
  Frame f{};
  f[0] = 0xFF;  // slot 0 = 0x0FFF = 4095, full scale
  f[1] = 0x0F;
  f[2] = 0x00;  // slot 1 = 0x0100 = 256
  f[3] = 0x01;
  f[4] = 0xFF;  // slot 2 = 0x00FF = 255
  f[5] = 0x00;
  auto counts = decode_frame(f);
  ASSERT_TRUE(counts.ok());
  EXPECT_EQ((*counts)[0], 4095);
  EXPECT_EQ((*counts)[1], 256);
  EXPECT_EQ((*counts)[2], 255);
  EXPECT_EQ((*counts)[3], 0);
}

// §1.9 and §2.5: the legacy REF driver computes lo + hi·255 (and without the mask). Documented and
// deliberately not reproduced: a count is lo + hi·256.
TEST(TactileCodec, LegacyTimes255QuirkIsNotReproduced) {
  Frame f{};
  f[0] = 0xFF;
  f[1] = 0x0F;  // legacy: 255 + 15·255 = 4080; correct: 4095
  f[2] = 0x00;
  f[3] = 0x08;  // legacy: 8·255 = 2040; correct: 2048
  auto counts = decode_frame(f);
  ASSERT_TRUE(counts.ok());
  EXPECT_EQ((*counts)[0], 4095);
  EXPECT_NE((*counts)[0], 4080);
  EXPECT_EQ((*counts)[1], 2048);
  EXPECT_NE((*counts)[1], 2040);
  Volts v;
  counts_to_volts(*counts, v);
  EXPECT_DOUBLE_EQ(v(0), 4095 * 3.3 / 4096);
  EXPECT_DOUBLE_EQ(v(1), 1.65);  // 2048 counts is exactly half of 3.3 V
}

// §2.5: the legacy driver also averaged each value with the previous one (a 2-tap mean). Here each
// frame stands alone: decoding the same frame after a different one gives the same counts.
TEST(TactileCodec, NoTwoTapMeanBetweenFrames) {
  Frame high{};
  high[0] = 0xFF;
  high[1] = 0x0F;
  const Frame low{};
  ASSERT_TRUE(decode_frame(high).ok());
  auto after = decode_frame(low);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ((*after)[0], 0);
}

TEST(TactileCodec, RejectsAHighNibbleInsteadOfMasking) {
  for (std::size_t slot : {0U, 11U, 24U}) {
    Frame f = ramp_frame();
    f[2 * slot + 1] |= 0x10;
    auto counts = decode_frame(f);
    ASSERT_FALSE(counts.ok()) << "slot " << slot;
    EXPECT_EQ(counts.error().code, FrameErrorCode::kHighNibble);
    EXPECT_EQ(counts.error().detail, slot);
    EXPECT_EQ(describe(counts.error()), "slot " + std::to_string(slot) +
                                            ": high byte has bits 7..4 set (not a 12-bit sample)");
  }
  // A low byte may be anything: 0xF0 there is a valid sample.
  Frame f{};
  f[0] = 0xF0;
  EXPECT_TRUE(decode_frame(f).ok());
}

TEST(TactileCodec, RejectsWrongLengths) {
  const std::vector<std::uint8_t> short_frame(49, 0);
  const std::vector<std::uint8_t> long_frame(51, 0);
  auto a = decode_frame(short_frame);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(describe(a.error()), "frame of 49 bytes, expected 50");
  auto b = decode_frame(long_frame);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().code, FrameErrorCode::kWrongLength);
  EXPECT_EQ(b.error().detail, 51U);
  EXPECT_FALSE(decode_frame(std::span<const std::uint8_t>{}).ok());
}

TEST(TactileCodec, EncodeIsTheExactInverse) {
  Counts counts{};
  for (std::size_t k = 0; k < kTaxelCount; ++k) {
    counts[k] = static_cast<std::uint16_t>(100 * k + 7);
  }
  auto frame = encode_frame(counts);
  ASSERT_TRUE(frame.ok());
  EXPECT_EQ(*frame, ramp_frame());
  auto back = decode_frame(*frame);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, counts);
}

TEST(TactileCodec, EncodeRefusesCountsAboveTwelveBits) {
  Counts counts{};
  counts[9] = 4096;
  auto frame = encode_frame(counts);
  ASSERT_FALSE(frame.ok());
  EXPECT_EQ(frame.error().code, FrameErrorCode::kCountRange);
  EXPECT_EQ(describe(frame.error()), "slot 9: count above 4095");
}

TEST(TactileCodec, VoltsAreCountsTimes3p3Over4096) {
  Counts counts{};
  counts[0] = 1;
  counts[5] = 1024;
  counts[24] = 3000;
  Volts v;
  counts_to_volts(counts, v);
  EXPECT_DOUBLE_EQ(v(0), 3.3 / 4096);
  EXPECT_DOUBLE_EQ(v(5), 0.825);
  EXPECT_DOUBLE_EQ(v(24), 3000 * 3.3 / 4096);
  EXPECT_DOUBLE_EQ(v(1), 0.0);
}

}  // namespace
