// Where WSG 50 frames begin in a byte stream read or written in chunks (protocols.md §1.2: AA AA
// AA, command id, payload length, payload, CRC): the frame-boundary detector a capture uses to
// start a run's record on a whole frame (capture/gate.hpp). Pure: a position in, a position out, no
// I/O.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace palpa::wsg50 {

// Where a stream stands between two chunks: in a frame's header, in its payload and CRC, or between
// frames. Bytes outside a frame (none from a working gripper) count as between frames until the
// next preamble, as the session's StreamParser skips them.
struct FramePosition {
  std::size_t header = 0;  // header bytes seen (preamble, id, length)
  std::size_t length = 0;  // payload length from the header
  std::size_t left = 0;    // payload and CRC bytes still to come
  bool at_boundary() const noexcept { return header == 0 && left == 0; }
};

struct BoundaryScan {
  FramePosition end;                 // the position after the chunk
  std::optional<std::size_t> first;  // offset of the first frame boundary in the chunk; the chunk's
                                     // size when only its end is one; nullopt when there is none
};

// Follows the stream from `start` through `bytes`.
BoundaryScan scan_frame_boundaries(FramePosition start,
                                   std::span<const std::uint8_t> bytes) noexcept;

}  // namespace palpa::wsg50
