#include "drivers/tactile/frame_codec.hpp"

#include <cstdio>

#include "palpa/byte_order.hpp"

namespace palpa::tactile {

std::string describe(const FrameError& error) {
  char text[96];
  switch (error.code) {
    case FrameErrorCode::kWrongLength:
      std::snprintf(text, sizeof text, "frame of %zu bytes, expected %zu", error.detail,
                    kFrameSize);
      break;
    case FrameErrorCode::kHighNibble:
      std::snprintf(text, sizeof text,
                    "slot %zu: high byte has bits 7..4 set (not a 12-bit sample)", error.detail);
      break;
    case FrameErrorCode::kCountRange:
      std::snprintf(text, sizeof text, "slot %zu: count above %u", error.detail,
                    static_cast<unsigned>(kMaxCount));
      break;
  }
  return text;
}

Result<Counts, FrameError> decode_frame(std::span<const std::uint8_t> bytes) noexcept {
  if (bytes.size() != kFrameSize) {
    return fail(FrameError{FrameErrorCode::kWrongLength, bytes.size()});
  }
  Counts counts{};
  for (std::size_t k = 0; k < kTaxelCount; ++k) {
    if ((bytes[2 * k + 1] & 0xF0U) != 0) {
      return fail(FrameError{FrameErrorCode::kHighNibble, k});
    }
    // Little-endian: the high byte weighs 256, not the legacy 255 of §1.9/§2.5.
    counts[k] = load_le16(bytes.data() + 2 * k);
  }
  return counts;
}

Result<Frame, FrameError> encode_frame(const Counts& counts) noexcept {
  Frame frame{};
  for (std::size_t k = 0; k < kTaxelCount; ++k) {
    if (counts[k] > kMaxCount) {
      return fail(FrameError{FrameErrorCode::kCountRange, k});
    }
    store_le16(frame.data() + 2 * k, counts[k]);
  }
  return frame;
}

void counts_to_volts(const Counts& counts, Volts& volts) noexcept {
  for (std::size_t k = 0; k < kTaxelCount; ++k) {
    volts(static_cast<Eigen::Index>(k)) = count_to_volts(counts[k]);
  }
}

}  // namespace palpa::tactile
