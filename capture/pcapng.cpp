#include "capture/pcapng.hpp"

#include <string_view>

#include "capture/packet.hpp"
#include "palpa/byte_order.hpp"

namespace palpa::capture::pcapng {
namespace {

void pad4(std::vector<std::uint8_t>& out) {
  while (out.size() % 4 != 0) {
    out.push_back(0);
  }
}
void option(std::vector<std::uint8_t>& out, std::uint16_t code, std::string_view value) {
  append_le16(out, code);
  append_le16(out, static_cast<std::uint16_t>(value.size()));
  out.insert(out.end(), value.begin(), value.end());
  pad4(out);
}
void end_of_options(std::vector<std::uint8_t>& out) {
  append_le32(out, 0);
}
// A 64-bit timestamp as pcapng writes it: the high 32 bits first.
void timestamp(std::vector<std::uint8_t>& out, std::uint64_t time_ns) {
  append_le32(out, static_cast<std::uint32_t>(time_ns >> 32));
  append_le32(out, static_cast<std::uint32_t>(time_ns));
}

// Writes the block's total length at `start` + 4 and at its end.
void close_block(std::vector<std::uint8_t>& out, std::size_t start) {
  const auto length = static_cast<std::uint32_t>(out.size() - start + 4);
  store_le32(out.data() + start + 4, length);
  append_le32(out, length);
}

void interface_block(std::vector<std::uint8_t>& out, std::uint16_t linktype, std::string_view name,
                     std::string_view description) {
  const std::size_t start = out.size();
  append_le32(out, kBlockInterface);
  append_le32(out, 0);
  append_le16(out, linktype);
  append_le16(out, 0);
  append_le32(out, 262144);                     // snaplen: nothing is cut
  option(out, 2, name);                         // if_name
  option(out, 3, description);                  // if_description
  option(out, 9, std::string_view("\x09", 1));  // if_tsresol: 10^-9 s
  end_of_options(out);
  close_block(out, start);
}

}  // namespace

void append_header(std::vector<std::uint8_t>& out) {
  const std::size_t start = out.size();
  append_le32(out, kBlockSectionHeader);
  append_le32(out, 0);
  append_le32(out, kByteOrderMagic);
  append_le16(out, 1);           // major version
  append_le16(out, 0);           // minor version
  append_le32(out, 0xFFFFFFFF);  // section length: not given
  append_le32(out, 0xFFFFFFFF);
  option(out, 4, "palpa");  // shb_userappl
  end_of_options(out);
  close_block(out, start);
  interface_block(out, kLinktypeEthernet, "palpa-network",
                  "FRI (UDP), WSG 50 (TCP or UDP), fingertip TCP bridges, as Ethernet/IPv4");
  interface_block(out, kLinktypeUser0, "palpa-serial",
                  "serial links; 4-byte header: version 1, device, direction, 0 (docs/capture.md)");
}

std::uint64_t packet_block_size(std::size_t captured, std::size_t comment_bytes) {
  const std::uint64_t options = comment_bytes == 0 ? 0 : 4 + ((comment_bytes + 3) / 4) * 4 + 4;
  return 32 + ((captured + 3) / 4) * 4 + options;
}

void append_packet_block(std::vector<std::uint8_t>& out, std::uint32_t interface_id,
                         std::uint64_t time_ns, std::span<const std::uint8_t> data,
                         std::string_view comment) {
  const std::size_t start = out.size();
  append_le32(out, kBlockEnhancedPacket);
  append_le32(out, 0);
  append_le32(out, interface_id);
  timestamp(out, time_ns);
  append_le32(out, static_cast<std::uint32_t>(data.size()));
  append_le32(out, static_cast<std::uint32_t>(data.size()));
  out.insert(out.end(), data.begin(), data.end());
  pad4(out);
  if (!comment.empty()) {
    option(out, 1, comment.substr(0, 0xFFFF));  // opt_comment
    end_of_options(out);
  }
  close_block(out, start);
}

void append_statistics_block(std::vector<std::uint8_t>& out, std::uint32_t interface_id,
                             std::uint64_t time_ns, std::string_view comment) {
  const std::size_t start = out.size();
  append_le32(out, kBlockInterfaceStatistics);
  append_le32(out, 0);
  append_le32(out, interface_id);
  timestamp(out, time_ns);
  option(out, 1, comment.substr(0, 0xFFFF));  // opt_comment
  append_le16(out, 3);                        // isb_endtime
  append_le16(out, 8);
  timestamp(out, time_ns);
  end_of_options(out);
  close_block(out, start);
}

}  // namespace palpa::capture::pcapng
