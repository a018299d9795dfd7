#include "drivers/wsg50/frame_boundary.hpp"

#include "drivers/wsg50/frame.hpp"

namespace palpa::wsg50 {

namespace {

FramePosition advance(FramePosition p, std::uint8_t byte) noexcept {
  if (p.left > 0) {
    --p.left;
    return p;
  }
  if (p.header < kPreambleSize) {
    p.header = byte == kPreambleByte ? p.header + 1 : 0;
    return p;
  }
  if (p.header == kPreambleSize) {  // the command id
    ++p.header;
    return p;
  }
  if (p.header == kPreambleSize + 1) {  // the length's low byte (§1.2: little-endian)
    p.length = byte;
    ++p.header;
    return p;
  }
  p.length |= static_cast<std::size_t>(byte) << 8;
  p.header = 0;
  p.left = p.length + (kFrameOverhead - kHeaderSize);  // payload and CRC
  return p;
}

}  // namespace

BoundaryScan scan_frame_boundaries(FramePosition start,
                                   std::span<const std::uint8_t> bytes) noexcept {
  BoundaryScan scan{start, std::nullopt};
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (!scan.first && scan.end.at_boundary()) {
      scan.first = i;
    }
    scan.end = advance(scan.end, bytes[i]);
  }
  if (!scan.first && scan.end.at_boundary()) {
    scan.first = bytes.size();
  }
  return scan;
}

}  // namespace palpa::wsg50
