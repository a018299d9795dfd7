// What a capture holds: every byte exchanged with a device, with its direction and time
// (docs/capture.md). Shared by the recorder (capture/recorder.hpp), the reader
// (capture/reader.hpp) and the replay transports built on them.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace palpa::capture {

enum class Device : std::uint8_t { kFri = 0, kWsg50 = 1, kFinger1 = 2, kFinger2 = 3 };
inline constexpr std::size_t kDeviceCount = 4;
const char* to_string(Device device);

enum class Direction : std::uint8_t {
  kToDevice = 0,    // palpad → device
  kFromDevice = 1,  // device → palpad
};
const char* to_string(Direction direction);

// How a device's bytes travel, hence how they are written: UDP datagrams and TCP segments in
// Ethernet/IPv4 frames, serial bytes (tty, CAN byte stream) in the palpa serial link type.
enum class Link : std::uint8_t { kUdp, kTcp, kSerial };

struct Endpoint {
  std::array<std::uint8_t, 4> address{};  // IPv4, network order; 0.0.0.0 matches any when reading
  std::uint16_t port = 0;                 // 0 matches any when reading

  bool operator==(const Endpoint&) const = default;
};

// "192.168.1.20" → the address; nullopt when the text is not a dotted IPv4 address.
std::optional<std::array<std::uint8_t, 4>> parse_ipv4(std::string_view text);
std::string to_string(const Endpoint& endpoint);  // "192.168.1.20:1000"

// One device's connection as configured. `local` is palpad's end: for TCP palpad is the client
// (it connects to the WSG 50 and to a fingertip's serial-to-TCP bridge), so `remote.port` is the
// well-known one (1000 for the WSG 50, protocols.md §1.1; 30200 for FRI, §3.1).
struct DeviceLink {
  Device device = Device::kFri;
  Link link = Link::kUdp;
  Endpoint local;
  Endpoint remote;
};

using Timestamp = std::chrono::time_point<std::chrono::system_clock, std::chrono::nanoseconds>;

// The end of a byte-stream link (TCP, serial), recorded where a session saw it: a read or write
// that ended with end of file (kClosed) or failed (kReset: connection reset, broken pipe, an I/O
// error — an unplugged USB serial adapter). In a capture a TCP FIN or RST segment, or a serial
// close record (docs/capture.md). The direction says whose end: kFromDevice, the device's (palpad
// saw it), kToDevice, palpad's. UDP has no end.
enum class LinkEnd : std::uint8_t { kNone = 0, kClosed = 1, kReset = 2 };
const char* to_string(LinkEnd end);

// One exchange: a datagram, or a chunk of a byte stream as it was read or written; or, with no
// bytes, the end of the link (`end` not kNone).
struct Record {
  Device device = Device::kFri;
  Direction direction = Direction::kToDevice;
  Timestamp time{};
  std::vector<std::uint8_t> bytes;
  LinkEnd end = LinkEnd::kNone;

  bool operator==(const Record&) const = default;
};

}  // namespace palpa::capture
