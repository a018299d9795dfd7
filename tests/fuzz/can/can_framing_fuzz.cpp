// libFuzzer target: the WSG 50 stream over CAN (drivers/transport/can_framing.hpp). The input is
// 9 bytes of CAN ids (flags: bit 0 extended, bit 1 an rx id is set; tx and rx, little-endian u32)
// and then raw 16-byte SocketCAN frames as the socket would read them. Every frame decodes or is
// refused with a message; the stream bytes they carry, framed again with valid ids, go through
// to_linux_frame / from_linux_frame unchanged and reassemble to the same bytes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

#include "drivers/transport/can_framing.hpp"

using namespace palpa::transport;

namespace {

std::uint32_t u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 9) {
    return 0;
  }
  CanIds ids;
  ids.extended = (data[0] & 1U) != 0;
  ids.tx = u32(data + 1);
  if ((data[0] & 2U) != 0) {
    ids.rx = u32(data + 5);
  }
  const bool valid = static_cast<bool>(validate(ids));
  std::vector<std::uint8_t> stream;
  for (std::size_t pos = 9; pos + kLinuxCanFrameSize <= size; pos += kLinuxCanFrameSize) {
    auto frame = from_linux_frame(
        std::span<const std::uint8_t, kLinuxCanFrameSize>(data + pos, kLinuxCanFrameSize));
    if (!frame) {
      if (frame.error().message.empty()) {
        std::abort();
      }
      continue;
    }
    if (frame->dlc > kCanMaxData) {
      std::abort();
    }
    const auto bytes = stream_bytes(*frame, ids);
    stream.insert(stream.end(), bytes.begin(), bytes.end());
  }
  if (!valid) {
    return 0;
  }
  // The host's side: its frames, as the socket writes and a receiver (rx = tx) reads them.
  const auto frames = split_into_can_frames(stream, ids);
  if (frames.size() != (stream.size() + kCanMaxData - 1) / kCanMaxData) {
    std::abort();
  }
  CanIds receiver = ids;
  receiver.rx = ids.tx;
  std::vector<std::uint8_t> again;
  for (const CanFrame& f : frames) {
    const auto raw = to_linux_frame(f);
    auto back = from_linux_frame(raw);
    if (!back || !(*back == f)) {
      std::abort();
    }
    const auto bytes = stream_bytes(*back, receiver);
    again.insert(again.end(), bytes.begin(), bytes.end());
  }
  if (again != stream) {
    std::abort();
  }
  return 0;
}
