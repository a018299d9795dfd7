// The pcapng blocks palpa writes (IETF draft-ietf-opsawg-pcapng): libpcap 1.10 writes only classic
// pcap, which holds one link type per file, and a run needs two (Ethernet for the network devices,
// palpa's serial records for the tty links). Little-endian, nanosecond timestamps.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace palpa::capture::pcapng {

inline constexpr std::uint32_t kBlockSectionHeader = 0x0A0D0D0A;
inline constexpr std::uint32_t kBlockInterface = 1;
inline constexpr std::uint32_t kBlockObsoletePacket = 2;
inline constexpr std::uint32_t kBlockSimplePacket = 3;
inline constexpr std::uint32_t kBlockInterfaceStatistics = 5;
inline constexpr std::uint32_t kBlockEnhancedPacket = 6;
inline constexpr std::uint32_t kByteOrderMagic = 0x1A2B3C4D;

// The interfaces of a palpa capture, in this order.
inline constexpr std::uint32_t kNetworkInterface = 0;  // LINKTYPE_ETHERNET
inline constexpr std::uint32_t kSerialInterface = 1;   // LINKTYPE_USER0, packet.hpp's serial record

// Section header block and the two interface description blocks (if_tsresol = 9: nanoseconds).
void append_header(std::vector<std::uint8_t>& out);

// The pcapng size of a packet block, with an opt_comment of `comment_bytes` bytes when not 0.
std::uint64_t packet_block_size(std::size_t captured, std::size_t comment_bytes = 0);
// An enhanced packet block; a non-empty `comment` becomes its opt_comment (Wireshark shows it as
// the packet's comment; palpad puts its run note there, docs/capture.md). At most 65535 bytes.
void append_packet_block(std::vector<std::uint8_t>& out, std::uint32_t interface_id,
                         std::uint64_t time_ns, std::span<const std::uint8_t> data,
                         std::string_view comment = {});
// The most an interface statistics block with a 65535-byte comment takes.
inline constexpr std::uint64_t kStatisticsBlockMaxBytes = 20 + 4 + 65536 + 12 + 4 + 4;
// An interface statistics block (pcapng's block for what is known at the end of a capture;
// Wireshark and tshark read past it) at `time_ns`, with `comment` as its opt_comment (cut to 65535
// bytes) and isb_endtime `time_ns`: palpad's recorded result of a run (docs/capture.md).
void append_statistics_block(std::vector<std::uint8_t>& out, std::uint32_t interface_id,
                             std::uint64_t time_ns, std::string_view comment);

}  // namespace palpa::capture::pcapng
