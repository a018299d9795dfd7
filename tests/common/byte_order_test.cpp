// The one byte-order definition (common/palpa/byte_order.hpp): the layouts the protocols fix —
// little-endian for the WSG 50, the fingertips, FRI 2.7 framing and pcapng; network order for the
// capture's IPv4/UDP/TCP headers.
#include "palpa/byte_order.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

namespace {

using palpa::append_le16;
using palpa::append_le32;
using palpa::load_be16;
using palpa::load_be32;
using palpa::load_le16;
using palpa::load_le32;
using palpa::store_be16;
using palpa::store_be32;
using palpa::store_le16;
using palpa::store_le32;
using Bytes = std::vector<std::uint8_t>;

TEST(ByteOrder, LittleEndianPutsTheLowByteFirst) {
  std::array<std::uint8_t, 4> b{};
  store_le16(b.data(), 0x1234);
  EXPECT_EQ(b[0], 0x34);
  EXPECT_EQ(b[1], 0x12);
  store_le32(b.data(), 0x0A0B0C0D);
  EXPECT_EQ(b, (std::array<std::uint8_t, 4>{0x0D, 0x0C, 0x0B, 0x0A}));
  EXPECT_EQ(load_le32(b.data()), 0x0A0B0C0Du);
  EXPECT_EQ(load_le16(b.data()), 0x0C0D);
}

TEST(ByteOrder, BigEndianPutsTheHighByteFirst) {
  std::array<std::uint8_t, 4> b{};
  store_be16(b.data(), 0x0800);  // the Ethernet type of IPv4
  EXPECT_EQ(b[0], 0x08);
  EXPECT_EQ(b[1], 0x00);
  store_be32(b.data(), 0xC0A80114);  // 192.168.1.20
  EXPECT_EQ(b, (std::array<std::uint8_t, 4>{192, 168, 1, 20}));
  EXPECT_EQ(load_be32(b.data()), 0xC0A80114u);
  EXPECT_EQ(load_be16(b.data() + 2), 0x0114);
}

TEST(ByteOrder, AppendsGrowTheVectorInLittleEndian) {
  Bytes out{0xAA};
  append_le16(out, 0xBEEF);
  append_le32(out, 0x1A2B3C4D);  // the pcapng byte-order magic
  EXPECT_EQ(out, (Bytes{0xAA, 0xEF, 0xBE, 0x4D, 0x3C, 0x2B, 0x1A}));
}

TEST(ByteOrder, LoadsReadUnalignedAndFullRangeValues) {
  const Bytes b{0x00, 0xFF, 0xFF, 0xFF, 0xFF, 0x80};
  EXPECT_EQ(load_le32(b.data() + 1), 0xFFFFFFFFu);
  EXPECT_EQ(load_le16(b.data() + 4), 0x80FF);
  EXPECT_EQ(load_be16(b.data() + 4), 0xFF80);
  static_assert(load_le16(std::array<std::uint8_t, 2>{0x01, 0x02}.data()) == 0x0201);
}

}  // namespace
