// Link-layer frames of a capture, built and parsed without allocation: Ethernet/IPv4/UDP and
// Ethernet/IPv4/TCP for the network devices, and palpa's serial link type (docs/capture.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "capture/format.hpp"
#include "palpa/result.hpp"

namespace palpa::capture {

// pcap/pcapng link types (www.tcpdump.org/linktypes.html).
inline constexpr std::uint16_t kLinktypeNull = 0;  // BSD loopback: 4-byte host-order family
inline constexpr std::uint16_t kLinktypeEthernet = 1;
inline constexpr std::uint16_t kLinktypeRaw = 101;       // raw IP
inline constexpr std::uint16_t kLinktypeLinuxSll = 113;  // tcpdump -i any (libpcap < 1.10)
inline constexpr std::uint16_t kLinktypeUser0 = 147;     // palpa's serial records
inline constexpr std::uint16_t kLinktypeIpv4 = 228;
inline constexpr std::uint16_t kLinktypeLinuxSll2 = 276;  // tcpdump -i any (libpcap ≥ 1.10)

// Palpa's serial record (LINKTYPE_USER0): a 4-byte header, then the bytes as read or written.
//   byte 0: header version, 1
//   byte 1: device (capture::Device: 0 FRI, 1 WSG 50, 2 fingertip 1, 3 fingertip 2)
//   byte 2: direction (0 palpad → device, 1 device → palpad)
//   byte 3: 0 for bytes; a close record (no bytes) says the link ended there: 1 closed (end of
//           file, a hang-up), 2 broken (an I/O error) — capture::LinkEnd
inline constexpr std::size_t kSerialHeaderBytes = 4;
inline constexpr std::uint8_t kSerialHeaderVersion = 1;

inline constexpr std::size_t kEthernetHeaderBytes = 14;
inline constexpr std::size_t kIpv4HeaderBytes = 20;
inline constexpr std::size_t kUdpHeaderBytes = 8;
inline constexpr std::size_t kTcpHeaderBytes = 20;
inline constexpr std::size_t kMaxFrameHeaderBytes =
    kEthernetHeaderBytes + kIpv4HeaderBytes + kTcpHeaderBytes;

// TCP flag bits.
inline constexpr std::uint8_t kTcpFin = 0x01;
inline constexpr std::uint8_t kTcpSyn = 0x02;
inline constexpr std::uint8_t kTcpRst = 0x04;
inline constexpr std::uint8_t kTcpPsh = 0x08;
inline constexpr std::uint8_t kTcpAck = 0x10;

// RFC 1071 one's-complement sum, folded and complemented; `initial` carries a pseudo-header sum.
std::uint16_t internet_checksum(std::span<const std::uint8_t> bytes, std::uint32_t initial = 0);

struct TcpFields {
  std::uint32_t seq = 0;
  std::uint32_t ack = 0;
  std::uint8_t flags = kTcpAck;
};

// Each writes one Ethernet frame into `out` with correct IPv4, UDP and TCP checksums and returns
// its size, or 0 when `out` is too small. The MAC addresses are 02:00 followed by the IPv4 address.
std::size_t build_udp_frame(std::span<std::uint8_t> out, const Endpoint& src, const Endpoint& dst,
                            std::uint16_t ip_id, std::span<const std::uint8_t> payload);
std::size_t build_tcp_frame(std::span<std::uint8_t> out, const Endpoint& src, const Endpoint& dst,
                            std::uint16_t ip_id, const TcpFields& tcp,
                            std::span<const std::uint8_t> payload);
std::size_t build_serial_record(std::span<std::uint8_t> out, Device device, Direction direction,
                                std::span<const std::uint8_t> payload);
// A serial close record: the header with `end` in byte 3, no bytes.
std::size_t build_serial_close(std::span<std::uint8_t> out, Device device, Direction direction,
                               LinkEnd end);

// An IPv4 UDP or TCP packet found in a frame; payload points into the frame.
struct TransportPacket {
  bool tcp = false;
  Endpoint src;
  Endpoint dst;
  TcpFields tcp_fields;
  bool fragment = false;  // an IPv4 fragment: ports and payload are not known
  std::span<const std::uint8_t> payload;
};

// nullopt for a frame that is not IPv4 UDP/TCP (ARP, IPv6, ICMP...): not palpa's traffic. An error
// for an IPv4 packet that is malformed: lengths that do not fit, a bad IPv4 header checksum.
// (UDP and TCP checksums are not checked: captures of a host's own traffic have them offloaded.)
Result<std::optional<TransportPacket>> parse_frame(std::uint16_t linktype,
                                                   std::span<const std::uint8_t> frame);

struct SerialPacket {
  Device device = Device::kFri;
  Direction direction = Direction::kToDevice;
  std::span<const std::uint8_t> payload;
  LinkEnd end = LinkEnd::kNone;  // a close record (then no payload)
};
Result<SerialPacket> parse_serial_record(std::span<const std::uint8_t> frame);

}  // namespace palpa::capture
