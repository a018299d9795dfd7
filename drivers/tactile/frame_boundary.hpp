// Where a fingertip's lock-step exchange starts over (protocols.md §2.3): the frame-boundary
// detector a capture uses (capture/gate.hpp). Every request palpad writes is one chunk of its own
// (tactile::LockstepSession writes 'a' or 'z' alone), and nothing is in flight when it is written:
// a frame request 'a' is a frame boundary, a handshake 'z' the start of a connection (or a
// recovery). Pure: no I/O.
#pragma once

#include <cstdint>
#include <span>

#include "drivers/tactile/types.hpp"

namespace palpa::tactile {

enum class RequestKind { kNone, kFrame, kHandshake };

// What a chunk palpad wrote to the fingertip starts with.
inline RequestKind request_kind(std::span<const std::uint8_t> written) noexcept {
  if (written.empty()) {
    return RequestKind::kNone;
  }
  if (written[0] == kRequestFrame) {
    return RequestKind::kFrame;
  }
  return written[0] == kRequestHandshake ? RequestKind::kHandshake : RequestKind::kNone;
}

}  // namespace palpa::tactile
