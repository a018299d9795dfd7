#include "capture/packet.hpp"

#include <cstring>

#include "palpa/byte_order.hpp"

namespace palpa::capture {
namespace {

std::uint32_t sum16(std::span<const std::uint8_t> bytes, std::uint32_t acc) {
  std::size_t i = 0;
  for (; i + 1 < bytes.size(); i += 2) {
    acc += load_be16(bytes.data() + i);
  }
  if (i < bytes.size()) {
    acc += static_cast<std::uint32_t>(bytes[i] << 8);
  }
  return acc;
}

std::uint32_t pseudo_header_sum(const Endpoint& src, const Endpoint& dst, std::uint8_t protocol,
                                std::size_t length) {
  std::uint32_t acc = sum16(src.address, 0);
  acc = sum16(dst.address, acc);
  acc += protocol;
  acc += static_cast<std::uint32_t>(length);
  return acc;
}

void mac_of(std::uint8_t* p, const Endpoint& e) {
  p[0] = 0x02;  // locally administered, unicast
  p[1] = 0x00;
  std::memcpy(p + 2, e.address.data(), 4);
}

// Ethernet and IPv4 headers; returns the offset of the transport header.
std::size_t put_ip_headers(std::uint8_t* p, const Endpoint& src, const Endpoint& dst,
                           std::uint16_t ip_id, std::uint8_t protocol, std::size_t ip_payload) {
  mac_of(p, dst);
  mac_of(p + 6, src);
  store_be16(p + 12, 0x0800);
  std::uint8_t* ip = p + kEthernetHeaderBytes;
  ip[0] = 0x45;
  ip[1] = 0;
  store_be16(ip + 2, static_cast<std::uint16_t>(kIpv4HeaderBytes + ip_payload));
  store_be16(ip + 4, ip_id);
  store_be16(ip + 6, 0x4000);  // don't fragment
  ip[8] = 64;
  ip[9] = protocol;
  store_be16(ip + 10, 0);
  std::memcpy(ip + 12, src.address.data(), 4);
  std::memcpy(ip + 16, dst.address.data(), 4);
  store_be16(ip + 10, internet_checksum({ip, kIpv4HeaderBytes}));
  return kEthernetHeaderBytes + kIpv4HeaderBytes;
}

Unexpected<Error> malformed(const char* what) {
  return fail(std::string("malformed packet: ") + what);
}

}  // namespace

std::uint16_t internet_checksum(std::span<const std::uint8_t> bytes, std::uint32_t initial) {
  std::uint32_t acc = sum16(bytes, initial);
  while ((acc >> 16) != 0) {
    acc = (acc & 0xFFFF) + (acc >> 16);
  }
  return static_cast<std::uint16_t>(~acc);
}

std::size_t build_udp_frame(std::span<std::uint8_t> out, const Endpoint& src, const Endpoint& dst,
                            std::uint16_t ip_id, std::span<const std::uint8_t> payload) {
  const std::size_t udp_len = kUdpHeaderBytes + payload.size();
  const std::size_t total = kEthernetHeaderBytes + kIpv4HeaderBytes + udp_len;
  if (out.size() < total || udp_len > 0xFFFF - kIpv4HeaderBytes) {
    return 0;
  }
  std::uint8_t* p = out.data();
  std::uint8_t* udp = p + put_ip_headers(p, src, dst, ip_id, 17, udp_len);
  store_be16(udp, src.port);
  store_be16(udp + 2, dst.port);
  store_be16(udp + 4, static_cast<std::uint16_t>(udp_len));
  store_be16(udp + 6, 0);
  if (!payload.empty()) {
    std::memcpy(udp + kUdpHeaderBytes, payload.data(), payload.size());
  }
  std::uint16_t sum = internet_checksum({udp, udp_len}, pseudo_header_sum(src, dst, 17, udp_len));
  store_be16(udp + 6, sum == 0 ? 0xFFFF : sum);  // 0 means "no checksum" in UDP (RFC 768)
  return total;
}

std::size_t build_tcp_frame(std::span<std::uint8_t> out, const Endpoint& src, const Endpoint& dst,
                            std::uint16_t ip_id, const TcpFields& tcp,
                            std::span<const std::uint8_t> payload) {
  const std::size_t tcp_len = kTcpHeaderBytes + payload.size();
  const std::size_t total = kEthernetHeaderBytes + kIpv4HeaderBytes + tcp_len;
  if (out.size() < total || tcp_len > 0xFFFF - kIpv4HeaderBytes) {
    return 0;
  }
  std::uint8_t* p = out.data();
  std::uint8_t* t = p + put_ip_headers(p, src, dst, ip_id, 6, tcp_len);
  store_be16(t, src.port);
  store_be16(t + 2, dst.port);
  store_be32(t + 4, tcp.seq);
  store_be32(t + 8, tcp.ack);
  t[12] = static_cast<std::uint8_t>((kTcpHeaderBytes / 4) << 4);
  t[13] = tcp.flags;
  store_be16(t + 14, 0xFFFF);  // window
  store_be16(t + 16, 0);
  store_be16(t + 18, 0);
  if (!payload.empty()) {
    std::memcpy(t + kTcpHeaderBytes, payload.data(), payload.size());
  }
  store_be16(t + 16, internet_checksum({t, tcp_len}, pseudo_header_sum(src, dst, 6, tcp_len)));
  return total;
}

std::size_t build_serial_record(std::span<std::uint8_t> out, Device device, Direction direction,
                                std::span<const std::uint8_t> payload) {
  const std::size_t total = kSerialHeaderBytes + payload.size();
  if (out.size() < total) {
    return 0;
  }
  out[0] = kSerialHeaderVersion;
  out[1] = static_cast<std::uint8_t>(device);
  out[2] = static_cast<std::uint8_t>(direction);
  out[3] = 0;
  if (!payload.empty()) {
    std::memcpy(out.data() + kSerialHeaderBytes, payload.data(), payload.size());
  }
  return total;
}

std::size_t build_serial_close(std::span<std::uint8_t> out, Device device, Direction direction,
                               LinkEnd end) {
  const std::size_t n = build_serial_record(out, device, direction, {});
  if (n != 0) {
    out[3] = static_cast<std::uint8_t>(end);
  }
  return n;
}

Result<std::optional<TransportPacket>> parse_frame(std::uint16_t linktype,
                                                   std::span<const std::uint8_t> f) {
  using Out = std::optional<TransportPacket>;
  std::size_t off = 0;
  switch (linktype) {
    case kLinktypeEthernet: {
      if (f.size() < kEthernetHeaderBytes) {
        return malformed("Ethernet frame shorter than its header");
      }
      std::uint16_t type = load_be16(f.data() + 12);
      off = kEthernetHeaderBytes;
      while (type == 0x8100 || type == 0x88A8) {  // VLAN tags
        if (f.size() < off + 4) {
          return malformed("VLAN tag cut short");
        }
        type = load_be16(f.data() + off + 2);
        off += 4;
      }
      if (type != 0x0800) {
        return Out{};
      }
      break;
    }
    case kLinktypeLinuxSll:
      if (f.size() < 16) {
        return malformed("Linux cooked header cut short");
      }
      if (load_be16(f.data() + 14) != 0x0800) {
        return Out{};
      }
      off = 16;
      break;
    case kLinktypeLinuxSll2:
      if (f.size() < 20) {
        return malformed("Linux cooked v2 header cut short");
      }
      if (load_be16(f.data()) != 0x0800) {
        return Out{};
      }
      off = 20;
      break;
    case kLinktypeNull:
      if (f.size() < 4) {
        return malformed("loopback header cut short");
      }
      // The family is in the capturing host's byte order: AF_INET is 2 everywhere.
      if (!((f[0] == 2 && f[1] == 0 && f[2] == 0 && f[3] == 0) ||
            (f[0] == 0 && f[1] == 0 && f[2] == 0 && f[3] == 2))) {
        return Out{};
      }
      off = 4;
      break;
    case kLinktypeRaw:
    case kLinktypeIpv4:
      break;
    default:
      return Out{};
  }
  const auto ip = f.subspan(off);
  if (ip.empty() || (ip[0] >> 4) != 4) {
    return Out{};  // IPv6 on a raw link
  }
  const std::size_t ihl = std::size_t{ip[0] & 0x0Fu} * 4;
  if (ihl < kIpv4HeaderBytes || ip.size() < ihl) {
    return malformed("IPv4 header cut short or too short");
  }
  const std::size_t total = load_be16(ip.data() + 2);
  if (total < ihl || total > ip.size()) {
    return malformed("IPv4 total length does not fit the frame");
  }
  if (internet_checksum(ip.first(ihl)) != 0) {
    return malformed("IPv4 header checksum mismatch");
  }
  const std::uint8_t protocol = ip[9];
  if (protocol != 6 && protocol != 17) {
    return Out{};
  }
  TransportPacket p;
  p.tcp = protocol == 6;
  std::memcpy(p.src.address.data(), ip.data() + 12, 4);
  std::memcpy(p.dst.address.data(), ip.data() + 16, 4);
  const std::uint16_t frag = load_be16(ip.data() + 6);
  if ((frag & 0x3FFF) != 0) {  // more-fragments flag or an offset
    p.fragment = true;
    return Out{p};
  }
  const auto body = ip.subspan(ihl, total - ihl);  // Ethernet padding beyond `total` is dropped
  if (p.tcp) {
    if (body.size() < kTcpHeaderBytes) {
      return malformed("TCP header cut short");
    }
    const std::size_t data_off = std::size_t{static_cast<std::uint8_t>(body[12] >> 4)} * 4;
    if (data_off < kTcpHeaderBytes || data_off > body.size()) {
      return malformed("TCP data offset does not fit the packet");
    }
    p.src.port = load_be16(body.data());
    p.dst.port = load_be16(body.data() + 2);
    p.tcp_fields.seq = load_be32(body.data() + 4);
    p.tcp_fields.ack = load_be32(body.data() + 8);
    p.tcp_fields.flags = body[13];
    p.payload = body.subspan(data_off);
  } else {
    if (body.size() < kUdpHeaderBytes) {
      return malformed("UDP header cut short");
    }
    const std::size_t udp_len = load_be16(body.data() + 4);
    if (udp_len < kUdpHeaderBytes || udp_len > body.size()) {
      return malformed("UDP length does not fit the packet");
    }
    p.src.port = load_be16(body.data());
    p.dst.port = load_be16(body.data() + 2);
    p.payload = body.subspan(kUdpHeaderBytes, udp_len - kUdpHeaderBytes);
  }
  return Out{p};
}

Result<SerialPacket> parse_serial_record(std::span<const std::uint8_t> f) {
  if (f.size() < kSerialHeaderBytes) {
    return malformed("serial record shorter than its 4-byte header");
  }
  if (f[0] != kSerialHeaderVersion) {
    return fail("malformed packet: serial record header version " + std::to_string(f[0]) +
                ", expected 1");
  }
  if (f[1] >= kDeviceCount) {
    return fail("malformed packet: serial record device " + std::to_string(f[1]) + " unknown");
  }
  if (f[2] > 1) {
    return fail("malformed packet: serial record direction " + std::to_string(f[2]) + " unknown");
  }
  if (f[3] > static_cast<std::uint8_t>(LinkEnd::kReset)) {
    return fail("malformed packet: serial record byte 3 is " + std::to_string(f[3]) +
                ", expected 0 (bytes), 1 or 2 (the link ended)");
  }
  const auto end = static_cast<LinkEnd>(f[3]);
  if (end != LinkEnd::kNone && f.size() > kSerialHeaderBytes) {
    return fail("malformed packet: a serial close record with " +
                std::to_string(f.size() - kSerialHeaderBytes) + " bytes (it carries none)");
  }
  return SerialPacket{static_cast<Device>(f[1]), static_cast<Direction>(f[2]),
                      f.subspan(kSerialHeaderBytes), end};
}

const char* to_string(Device device) {
  switch (device) {
    case Device::kFri:
      return "fri";
    case Device::kWsg50:
      return "wsg50";
    case Device::kFinger1:
      return "finger1";
    case Device::kFinger2:
      return "finger2";
  }
  return "unknown";
}

const char* to_string(LinkEnd end) {
  switch (end) {
    case LinkEnd::kNone:
      return "none";
    case LinkEnd::kClosed:
      return "closed";
    case LinkEnd::kReset:
      return "reset";
  }
  return "unknown";
}

const char* to_string(Direction direction) {
  return direction == Direction::kToDevice ? "to device" : "from device";
}

std::optional<std::array<std::uint8_t, 4>> parse_ipv4(std::string_view text) {
  std::array<std::uint8_t, 4> out{};
  std::size_t part = 0;
  unsigned value = 0;
  std::size_t digits = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == '.') {
      if (digits == 0 || part > 3) {
        return std::nullopt;
      }
      out[part++] = static_cast<std::uint8_t>(value);
      value = 0;
      digits = 0;
      continue;
    }
    if (text[i] < '0' || text[i] > '9' || digits == 3) {
      return std::nullopt;
    }
    value = value * 10 + static_cast<unsigned>(text[i] - '0');
    ++digits;
    if (value > 255) {
      return std::nullopt;
    }
  }
  if (part != 4) {
    return std::nullopt;
  }
  return out;
}

std::string to_string(const Endpoint& e) {
  return std::to_string(e.address[0]) + "." + std::to_string(e.address[1]) + "." +
         std::to_string(e.address[2]) + "." + std::to_string(e.address[3]) + ":" +
         std::to_string(e.port);
}

}  // namespace palpa::capture
