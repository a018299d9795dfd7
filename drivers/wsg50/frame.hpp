// WSG 50 frames (protocols.md §1.2): AA AA AA, command id, payload length (uint16 LE), payload,
// CRC-16 of everything before it (low byte first). Pure: no I/O.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "palpa/result.hpp"

namespace palpa::wsg50 {

inline constexpr std::uint8_t kPreambleByte = 0xAA;
inline constexpr std::size_t kPreambleSize = 3;
inline constexpr std::size_t kHeaderSize = 6;           // preamble, id, length
inline constexpr std::size_t kFrameOverhead = 8;        // header and CRC
inline constexpr std::size_t kMaxPayloadLimit = 65535;  // the length field's range (§1.2)
// What palpa accepts by default: the largest payload any command of §1.7 produces is far below
// this; a larger length is treated as corruption, not buffered.
inline constexpr std::size_t kDefaultMaxPayload = 1024;

struct Frame {
  std::uint8_t id = 0;
  std::vector<std::uint8_t> payload;

  friend bool operator==(const Frame&, const Frame&) = default;
};

// Appends one whole frame (header, payload, CRC) to `out`. The payload must fit the length field.
void append_frame(std::vector<std::uint8_t>& out, std::uint8_t id,
                  std::span<const std::uint8_t> payload);
std::vector<std::uint8_t> encode_frame(std::uint8_t id, std::span<const std::uint8_t> payload);
inline std::vector<std::uint8_t> encode_frame(const Frame& f) {
  return encode_frame(f.id, f.payload);
}

enum class StreamErrc {
  kBadCrc,  // a complete frame whose CRC residue is not 0; `id` and `length` from its header
  kOversizeLength,  // a header whose length exceeds the configured maximum; nothing was buffered
                    // for it
  kTruncated,       // the stream ended inside a frame
  kNotOneFrame,     // decode_frame: the bytes are not exactly one frame
};

struct StreamError {
  StreamErrc code{};
  std::uint8_t id = 0;     // the id from the header, when one was read
  std::size_t length = 0;  // the payload length from the header, when one was read
  std::string message() const;
};

struct StreamStats {
  std::uint64_t frames = 0;
  std::uint64_t bad_crc = 0;
  std::uint64_t oversize = 0;
  std::uint64_t truncated = 0;
  std::uint64_t skipped_bytes = 0;  // bytes outside any frame (garbage before a preamble, resyncs)
};

// Exactly one frame in `bytes`, CRC checked; max_payload bounds the length.
Result<Frame, StreamError> decode_frame(std::span<const std::uint8_t> bytes,
                                        std::size_t max_payload = kMaxPayloadLimit);

// Reassembles frames from a byte stream: several frames per read, frames split across reads,
// garbage skipped until AA AA AA. A length above the maximum is rejected as soon as the header is
// complete (the payload is never waited for); the CRC over the whole frame is checked before the
// payload is copied out. After a bad CRC or an oversize length the parser resynchronises from the
// byte after the rejected preamble, so a real frame hidden inside a corrupt one is still found.
class StreamParser {
 public:
  explicit StreamParser(std::size_t max_payload = kDefaultMaxPayload);

  void feed(std::span<const std::uint8_t> bytes);
  // The next frame or stream error, or nullopt when more bytes are needed.
  std::optional<Result<Frame, StreamError>> next();
  // End of stream: reports a partial frame still buffered (kTruncated) and forgets it.
  std::optional<StreamError> finish();
  void reset();

  std::size_t buffered() const noexcept { return buffer_.size() - pos_; }
  std::size_t max_payload() const noexcept { return max_payload_; }
  const StreamStats& stats() const noexcept { return stats_; }

 private:
  void compact();

  std::size_t max_payload_;
  std::vector<std::uint8_t> buffer_;
  std::size_t pos_ = 0;  // first byte not yet consumed
  StreamStats stats_;
};

}  // namespace palpa::wsg50
