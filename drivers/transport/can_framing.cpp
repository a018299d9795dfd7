#include "drivers/transport/can_framing.hpp"

#include <linux/can.h>

#include <algorithm>
#include <cstring>

namespace palpa::transport {

static_assert(sizeof(struct can_frame) == kLinuxCanFrameSize);

Status validate(const CanIds& ids) {
  const std::uint32_t max = ids.extended ? kCanExtendedIdMax : kCanStandardIdMax;
  if (ids.tx > max) {
    return fail("can tx id " + std::to_string(ids.tx) + " out of range");
  }
  if (ids.rx && *ids.rx > max) {
    return fail("can rx id " + std::to_string(*ids.rx) + " out of range");
  }
  return {};
}

std::vector<CanFrame> split_into_can_frames(std::span<const std::uint8_t> bytes,
                                            const CanIds& ids) {
  std::vector<CanFrame> frames;
  frames.reserve((bytes.size() + kCanMaxData - 1) / kCanMaxData);
  for (std::size_t pos = 0; pos < bytes.size(); pos += kCanMaxData) {
    CanFrame f;
    f.id = ids.tx;
    f.extended = ids.extended;
    f.dlc = static_cast<std::uint8_t>(std::min(kCanMaxData, bytes.size() - pos));
    std::memcpy(f.data.data(), bytes.data() + pos, f.dlc);
    frames.push_back(f);
  }
  return frames;
}

std::span<const std::uint8_t> stream_bytes(const CanFrame& frame, const CanIds& ids) {
  if (ids.rx && (frame.id != *ids.rx || frame.extended != ids.extended)) {
    return {};
  }
  return frame.bytes();
}

std::array<std::uint8_t, kLinuxCanFrameSize> to_linux_frame(const CanFrame& frame) {
  struct can_frame raw {};
  raw.can_id =
      frame.extended ? ((frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (frame.id & CAN_SFF_MASK);
  raw.can_dlc = frame.dlc;
  std::memcpy(raw.data, frame.data.data(), kCanMaxData);
  std::array<std::uint8_t, kLinuxCanFrameSize> out{};
  std::memcpy(out.data(), &raw, sizeof raw);
  return out;
}

Result<CanFrame> from_linux_frame(std::span<const std::uint8_t, kLinuxCanFrameSize> raw) {
  struct can_frame f {};
  std::memcpy(&f, raw.data(), sizeof f);
  if ((f.can_id & (CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0) {
    return fail("can: remote or error frame");
  }
  if (f.can_dlc > kCanMaxData) {
    return fail("can: dlc " + std::to_string(f.can_dlc) + " above 8");
  }
  CanFrame out;
  out.extended = (f.can_id & CAN_EFF_FLAG) != 0;
  out.id = out.extended ? (f.can_id & CAN_EFF_MASK) : (f.can_id & CAN_SFF_MASK);
  out.dlc = f.can_dlc;
  std::memcpy(out.data.data(), f.data, kCanMaxData);
  return out;
}

}  // namespace palpa::transport
