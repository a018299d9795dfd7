// FRI codec: datagram bytes ↔ the structs of messages.hpp, wire-compatible with the KUKA client SDK
// (protocols.md §3.2–§3.4). Pure and allocation-free: safe on the cycle path and fuzzable.
//
// Decoding uses the nanopb structures generated from fri_messages.proto (static arrays, no
// callbacks). Encoding writes fields in tag order with nanopb's stream primitives, because the
// nanopb library always packs static arrays while the SDK writes JointValues unpacked (§3.3).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/fri/messages.hpp"
#include "palpa/result.hpp"

namespace palpa::fri {

enum class DecodeError : std::uint8_t {
  kTooLong,                 // datagram above kMaxDatagramSize
  kFramingLength,           // 2.7: length prefix missing or not matching the datagram
  kCrcMismatch,             // 2.7: CRC-32 of the protobuf bytes differs
  kMalformed,               // not a valid protobuf encoding of the message
  kMissingRequiredField,    // a required field (§3.3) is absent
  kArrayOverLimit,          // a repeated field above its static limit (§3.3)
  kStringOverLimit,         // a string above 63 characters
  kWrongMessageIdentifier,  // header.messageIdentifier is not the expected one (§3.4)
  kArrayCountWrong,         // a joint array with neither 0 nor 7 values, or a short vector (§3.3)
  kEnumOutOfRange,          // an enum value not in §3.5
};
inline constexpr std::size_t kDecodeErrorCount = 10;
const char* to_string(DecodeError e) noexcept;

enum class EncodeError : std::uint8_t {
  kBufferTooSmall,  // the output span, or the 1500-byte limit, is too small for the message
};
const char* to_string(EncodeError e) noexcept;

using DecodeResult = Result<void, DecodeError>;
using EncodeResult = Result<std::size_t, EncodeError>;  // bytes written

// Monitoring messages (controller → client). `out` is overwritten; fields of the other schema
// version are ignored as the SDK of that version would (unknown tags).
DecodeResult decode_monitoring(std::span<const std::uint8_t> datagram, Version version,
                               MonitoringMessage& out) noexcept;
EncodeResult encode_monitoring(const MonitoringMessage& message, Version version,
                               JointArrayEncoding joints, std::span<std::uint8_t> out) noexcept;

// Command messages (client → controller).
DecodeResult decode_command(std::span<const std::uint8_t> datagram, Version version,
                            CommandMessage& out) noexcept;
EncodeResult encode_command(const CommandMessage& message, Version version,
                            std::span<std::uint8_t> out,
                            JointArrayEncoding joints = JointArrayEncoding::kUnpacked) noexcept;

// CRC-32 of the 2.7 framing (§3.2): reflected, polynomial 0xEDB88320, init and final XOR
// 0xFFFFFFFF.
std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace palpa::fri
