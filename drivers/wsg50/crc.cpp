#include "drivers/wsg50/crc.hpp"

#include <array>

namespace palpa::wsg50 {
namespace {

constexpr std::array<std::uint16_t, 256> make_table() {
  std::array<std::uint16_t, 256> table{};
  for (unsigned n = 0; n < 256; ++n) {
    unsigned c = n << 8;
    for (int bit = 0; bit < 8; ++bit) {
      c = (c & 0x8000U) != 0 ? (c << 1) ^ 0x1021U : c << 1;
    }
    table[n] = static_cast<std::uint16_t>(c & 0xFFFFU);
  }
  return table;
}

constexpr auto kTable = make_table();
static_assert(kTable[1] == 0x1021 && kTable[2] == 0x2042 && kTable[255] == 0x1EF0);  // §1.2.1

}  // namespace

std::uint16_t crc16_update(std::uint16_t crc, std::uint8_t byte) noexcept {
  return static_cast<std::uint16_t>(kTable[(crc ^ byte) & 0xFFU] ^ (crc >> 8));
}

std::uint16_t crc16_update(std::uint16_t crc, std::span<const std::uint8_t> bytes) noexcept {
  for (const std::uint8_t b : bytes) {
    crc = crc16_update(crc, b);
  }
  return crc;
}

}  // namespace palpa::wsg50
