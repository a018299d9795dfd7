// Reads a capture back into the device exchanges it holds: palpa's own pcapng files, and pcap or
// pcapng files taken with tcpdump/dumpcap on the cell's network (docs/capture.md). The replay
// transports build on it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "capture/format.hpp"
#include "palpa/result.hpp"

namespace palpa::capture {

// What went wrong and where: `packet` is the 1-based number of the packet (as Wireshark counts
// them) at or after which the file is bad, 0 for the file as a whole. `message` names it too.
struct CaptureError {
  std::size_t packet = 0;
  std::string message;
  std::string file;  // the capture's path (or the name given to an in-memory capture)

  // "capture run.pcapng: packet 12: malformed packet: IPv4 header checksum mismatch"
  std::string describe() const;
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
// than the packet before it, bytes missing from a TCP stream, an IPv4 fragment of a device's
// traffic.
Result<std::vector<Record>, CaptureError> read_capture(const std::filesystem::path& path,
                                                       const ReadOptions& options);

// The same records with the number of the packet each came from (for a TCP chunk: the segment that
// carried its first byte), so that a replay can name the packet where a run diverged.
struct Capture {
  std::vector<Record> records;
  std::vector<std::size_t> packets;  // packets[i]: 1-based packet number of records[i]
  // pcapng comments (opt_comment) of every packet, the devices' or not, and of interface
  // statistics blocks, in file order: where palpad's run note and its recorded result are
  // (docs/capture.md).
  struct Comment {
    std::size_t packet = 0;  // the packet (1-based); for statistics, the last packet before it
    std::string text;
    bool statistics = false;  // of an interface statistics block, not a packet
  };
  std::vector<Comment> comments;
};
Result<Capture, CaptureError> load_capture(const std::filesystem::path& path,
                                           const ReadOptions& options);
// A capture file's bytes already in memory (the fuzzer, edited captures); `name` goes into errors.
Result<Capture, CaptureError> load_capture(std::span<const std::uint8_t> bytes,
                                           const std::string& name, const ReadOptions& options);

}  // namespace palpa::capture
