// 50-byte frame ↔ 25 counts ↔ volts (protocols.md §2.3–§2.5). Pure; allocates nothing.
#pragma once

#include "drivers/tactile/types.hpp"
#include "palpa/result.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace palpa::tactile {

enum class FrameErrorCode {
  kWrongLength,  // detail = the length received
  kHighNibble,   // detail = the slot whose high byte has bits 7..4 set
  kCountRange,   // encoding only: detail = the slot whose count exceeds 4095
};

struct FrameError {
  FrameErrorCode code;
  std::size_t detail;
};

// "frame of 49 bytes, expected 50", "slot 7: high byte has bits 7..4 set (...)", ...
std::string describe(const FrameError& error);

// Counts in slot order: count_k = b[2k] + (b[2k+1] & 0x0F) · 256 (§2.3, §2.5). The firmware forces
// the upper nibble of b[2k+1] to zero, so a frame where it is not zero is out of step or corrupted
// and is rejected rather than masked.
Result<Counts, FrameError> decode_frame(std::span<const std::uint8_t> bytes) noexcept;

// The inverse, as the firmware sends it; a count above 4095 is an error, never truncated.
Result<Frame, FrameError> encode_frame(const Counts& counts) noexcept;

inline double count_to_volts(std::uint16_t count) noexcept {
  return static_cast<double>(count) * kVoltsPerCount;
}
void counts_to_volts(const Counts& counts, Volts& volts) noexcept;

}  // namespace palpa::tactile
