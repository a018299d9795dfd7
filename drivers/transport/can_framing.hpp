// The WSG 50 byte stream over CAN (protocols.md §1.10): the unchanged serial byte stream cut into
// consecutive classic CAN frames of up to 8 data bytes, the last one shorter; no segmentation
// header, no sequence numbers. CAN ids come from configuration (the gripper-side ids are UNCERTAIN;
// NALT sends everything with id 0x001). Pure: no socket, testable where the kernel has no PF_CAN.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "palpa/result.hpp"

namespace palpa::transport {

inline constexpr std::size_t kCanMaxData = 8;
inline constexpr std::uint32_t kCanStandardIdMax = 0x7FF;
inline constexpr std::uint32_t kCanExtendedIdMax = 0x1FFFFFFF;
inline constexpr std::size_t kLinuxCanFrameSize = 16;  // sizeof(struct can_frame)

struct CanIds {
  std::uint32_t tx = 0x001;         // id of every frame the host sends (NALT's configuration)
  std::optional<std::uint32_t> rx;  // accept only this id; any id when unset (NALT does not check)
  bool extended = false;            // 29-bit ids
};

struct CanFrame {
  std::uint32_t id = 0;
  bool extended = false;
  std::uint8_t dlc = 0;
  std::array<std::uint8_t, kCanMaxData> data{};

  std::span<const std::uint8_t> bytes() const { return std::span(data).first(dlc); }
  friend bool operator==(const CanFrame&, const CanFrame&) = default;
};

// Checks ids against the 11- or 29-bit range.
Status validate(const CanIds& ids);

// The frames that carry `bytes`, in order.
std::vector<CanFrame> split_into_can_frames(std::span<const std::uint8_t> bytes, const CanIds& ids);

// The stream bytes a received frame contributes: its data when the id matches, else nothing. Remote
// and error frames contribute nothing.
std::span<const std::uint8_t> stream_bytes(const CanFrame& frame, const CanIds& ids);

// struct can_frame as the Linux SocketCAN raw socket reads and writes it (16 bytes).
std::array<std::uint8_t, kLinuxCanFrameSize> to_linux_frame(const CanFrame& frame);
// Rejects a DLC above 8 and remote/error frames.
Result<CanFrame> from_linux_frame(std::span<const std::uint8_t, kLinuxCanFrameSize> raw);

}  // namespace palpa::transport
