// The capture recorder: every device exchange of a run, written as a pcapng file that Wireshark,
// tshark and capture/reader.hpp read (docs/capture.md).
//
// record() is the tap the device sessions call on the cycle path: it copies the bytes into
// preallocated slots of a lock-free queue (no allocation, no lock, no system call) and returns at
// once; a full queue is counted, never waited for. A writer thread drains the queue into the file.
// The file is size-bounded; a write error (a full disk) stops the writing and is counted, the cycle
// never notices.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "capture/format.hpp"
#include "palpa/result.hpp"

namespace palpa::capture {

// One queue slot carries up to this many bytes: a whole FRI datagram (protocol maximum 1500).
// Longer chunks take several slots (several packets in the file; a UDP datagram above it is split).
inline constexpr std::size_t kSlotBytes = 1500;

struct RecorderOptions {
  std::filesystem::path path;                        // the capture file (created or truncated)
  std::uint64_t max_bytes = std::uint64_t{1} << 30;  // the file never grows beyond this
  std::size_t queue_slots = 8192;                    // ~2 s of a 1 kHz FRI cycle with all devices
  std::chrono::milliseconds drain_period{10};
  // How each device's bytes are framed; a device not listed is written as serial records.
  std::vector<DeviceLink> links;
};

struct RecorderStats {
  std::uint64_t records = 0;              // record() calls accepted
  std::uint64_t packets_written = 0;      // packets in the file (TCP handshakes included)
  std::uint64_t bytes_written = 0;        // file size
  std::uint64_t dropped_queue_full = 0;   // record() calls refused: the writer fell behind
  std::uint64_t dropped_size_limit = 0;   // records not written: the file reached max_bytes
  std::uint64_t dropped_write_error = 0;  // packets not written: lost in or after a failed write
  std::uint64_t write_errors = 0;         // failed writes (e.g. ENOSPC)
  int last_errno = 0;                     // of the last failed write
  bool size_limit_reached = false;
  std::uint64_t timestamps_clamped = 0;  // records written with the previous time (clock went back)
};

class Recorder {
 public:
  // Creates the file, writes the pcapng section header and interface blocks, starts the writer.
  static Result<std::unique_ptr<Recorder>> open(RecorderOptions options);

  ~Recorder();  // close()
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Cycle-safe. Calls for one device and direction come from one thread at a time (its session's).
  // False when the bytes could not all be queued, or after close() (counted in dropped_queue_full).
  bool record(Device device, Direction direction, Timestamp time,
              std::span<const std::uint8_t> bytes) noexcept;
  // The end of a device's link, seen by its session at `time` (cycle-safe as record()): from the
  // device (kFromDevice: its FIN or RST, a tty hang-up) or palpad's own. A TCP link gets a FIN
  // (and, for the device's FIN, palpad's FIN and the last ACK: the sessions close at once) or an
  // RST segment with the connection's sequence numbers, and its next bytes a new handshake; a
  // serial link a close record; UDP nothing (false, not counted as a drop).
  bool record_end(Device device, Direction direction, Timestamp time, LinkEnd end) noexcept;

  // Writes what is queued and closes the file; the first write error if there was one. Idempotent.
  Status close();

  // A comment (palpad's run note, docs/capture.md) for the first packet written after this call,
  // as its pcapng opt_comment (at most 65535 bytes). Not for the cycle: it takes a lock.
  void annotate(std::string comment);

  RecorderStats stats() const;
  const std::filesystem::path& path() const;

  struct Impl;

 private:
  explicit Recorder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace palpa::capture
