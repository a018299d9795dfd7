// Reads a capture back into the device exchanges it holds: palpa's own pcapng files, and pcap or
// pcapng files taken with tcpdump/dumpcap on the cell's network (docs/capture.md). The replay
// transports build on it.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "daemon/capture/capture.hpp"
#include "palpa/result.hpp"

namespace palpa::capture {

// What went wrong and where: `packet` is the 1-based number of the packet (as Wireshark counts
// them) at or after which the file is bad, 0 for the file as a whole. `message` names it too.
struct CaptureError {
  std::size_t packet = 0;
  std::string message;
};

struct ReadOptions {
  // Which packets belong to which device: a UDP/TCP packet between a link's local and remote
  // endpoints (0.0.0.0 and port 0 match any) is that device's; other traffic is skipped. Serial
  // records carry their device and are always taken.
  std::vector<DeviceLink> links;
};

// Every exchange in file order, with each TCP direction reassembled by sequence number (duplicates
// and retransmissions dropped, out-of-order segments put back in order; a chunk is timed by the
// packet that completed it). Errors: a truncated or corrupted file or packet, a timestamp earlier
// than the packet before it, bytes missing from a TCP stream, an IPv4 fragment of a device's traffic.
Result<std::vector<Record>, CaptureError> read_capture(const std::filesystem::path& path,
                                                      const ReadOptions& options);

}  // namespace palpa::capture
