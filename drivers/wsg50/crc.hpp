// The WSG 50's own CRC-16 (protocols.md §1.2.1). Not a catalogued CRC: the table is the MSB-first
// CCITT table for 0x1021, but the update shifts right like a reflected CRC. Do not substitute
// CRC-16/CCITT-FALSE, KERMIT or XMODEM.
#pragma once

#include <cstdint>
#include <span>

namespace palpa::wsg50 {

inline constexpr std::uint16_t kCrcInit = 0xFFFF;
// The CRC state after the preamble AA AA AA (§1.2.1), for receivers that skip it.
inline constexpr std::uint16_t kCrcAfterPreamble = 0x50F5;

// Continues `crc` over `bytes`. Running it over a whole frame including its two CRC bytes (low byte
// first) yields 0.
std::uint16_t crc16_update(std::uint16_t crc, std::span<const std::uint8_t> bytes) noexcept;
std::uint16_t crc16_update(std::uint16_t crc, std::uint8_t byte) noexcept;

inline std::uint16_t crc16(std::span<const std::uint8_t> bytes) noexcept {
  return crc16_update(kCrcInit, bytes);
}

}  // namespace palpa::wsg50
