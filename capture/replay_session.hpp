// Replay: the device sessions run against a capture instead of the devices (docs/capture.md,
// "Replay"). open_replay() reads a capture (palpa's own, or tcpdump's from the cell), keeps the
// records of the configured devices, and hands out one replay endpoint per device:
//   - wsg50 / a fingertip: a ByteTransport (stream()) or a tactile::FingerLink (finger_link()) that
//     serves the recorded device → palpad bytes to the session's reads and checks every byte the
//     session writes against the recorded palpad → device bytes;
//   - FRI: a DatagramSink (fri()) attached to the fri::ClientSession's replay seam, which delivers
//     the recorded monitoring datagrams to the session's cycle and compares each answer with the
//     recorded command datagram.
// A device → palpad record is delivered only once everything recorded before it has happened (every
// earlier record of every device, Ordering::kGlobal, or of its own device, kPerDevice), so the
// sessions see the exchange in the recorded order; with Pacing::kRecorded also not before its
// recorded time under the replay's virtual clock (capture time = first record's time + speed ×
// elapsed steady time since the replay started).
//
// The first byte the daemon sends that the capture did not (other bytes, or more bytes) stops the
// replay: first_divergence() says where, every endpoint fails its pending and later operations, and
// on_end() runs. Everything runs on the io_context given, from its one thread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "capture/format.hpp"
#include "capture/reader.hpp"
#include "drivers/transport/byte_transport.hpp"
#include "drivers/transport/datagram_sink.hpp"
#include "palpa/asio.hpp"
#include "palpa/result.hpp"

namespace palpa::tactile {
class FingerLink;
}

namespace palpa::transport {

enum class Pacing {
  kAsFastAsPossible,  // each record as soon as the records before it have happened
  kRecorded,          // and not before its recorded time, scaled by `speed`
};

enum class Ordering {
  kGlobal,     // a device → palpad record waits for every earlier record of every device
  kPerDevice,  // only for the earlier records of its own device
};

struct ReplayOptions {
  // The configured devices (the daemon's DeviceLinks): which packets are whose, and which devices
  // are replayed. Records of devices not listed are left out (and counted in ignored_records()).
  std::vector<capture::DeviceLink> links;
  Pacing pacing = Pacing::kAsFastAsPossible;
  double speed = 1.0;  // kRecorded: capture seconds per real second (> 0)
  Ordering ordering = Ordering::kGlobal;
};

// Where the daemon first did something the capture did not.
struct Divergence {
  capture::Device device = capture::Device::kFri;
  capture::Direction direction = capture::Direction::kToDevice;
  // 1-based number of the capture packet that holds the expected bytes; 0 when the capture had
  // nothing more for this device (the daemon sent more than was recorded).
  std::size_t packet = 0;
  std::size_t offset = 0;              // of the first differing byte, in that packet's payload
  std::vector<std::uint8_t> expected;  // the recorded bytes from `offset` on (at most 16)
  std::vector<std::uint8_t> got;       // what the daemon sent from there (at most 16)
  std::string detail;                  // e.g. "no answer to the monitoring datagram of packet 7"

  // "wsg50 to device: packet 12 offset 3: expected 21 01 00 00, got 22 01 00 00"
  std::string describe() const;
};

// How far a replay got; what the daemon still owes when it stopped early.
struct ReplayProgress {
  std::size_t records_done = 0;
  std::size_t records_total = 0;
  // The first record not replayed yet: its device, direction and packet (0 when all are done).
  capture::Device next_device = capture::Device::kFri;
  capture::Direction next_direction = capture::Direction::kToDevice;
  std::size_t next_packet = 0;

  // "1200 of 1234 records; next: packet 1201, fri from device"
  std::string describe() const;
};

class ReplayEngine;
class ReplayStream;
class ReplayDatagrams;

// The handle the daemon holds for a replay.
class ReplaySet {
 public:
  // A ByteTransport over a device's recorded bytes (the WSG 50, or a fingertip through a session
  // that takes a ByteTransport); nullptr when the device is not configured. The same object each
  // call.
  std::shared_ptr<ByteTransport> stream(capture::Device device) const;
  // A fingertip link for a tactile::LockstepSession (kFinger1 or kFinger2); nullptr when the device
  // is not configured. Each call makes a new link over the same recorded stream.
  std::unique_ptr<tactile::FingerLink> finger_link(capture::Device device) const;
  // The FRI replay source; nullptr when FRI is not configured. Attach it to the client session:
  //   session.set_datagram_sink(replay.fri());
  //   replay.fri()->attach([&session](auto datagram, auto from, auto at) { session.inject(datagram,
  //   from, at); });
  // (or attach_fri(session) below); don't start() the session's socket.
  ReplayDatagrams* fri() const;
  template <class FriClientSession>
  void attach_fri(FriClientSession& session) const;

  // Starts the virtual clock and the deliveries; the first connect, read or attach starts it too.
  void start();
  // Ends the replay without a divergence: later operations fail with operation_aborted. Idempotent.
  void close();
  // The point where the recording stopped (palpad: the end of the run,
  // Cell::set_recorder(nullptr)): from here on what the daemon sends is taken without comparing (it
  // was not recorded, e.g. the gripper opening after the run); the records still due are delivered
  // as before.
  void recording_ended();
  // Runs once, posted, when the replay ends: every record replayed, a divergence, or close().
  void on_end(std::function<void()> handler);

  bool finished() const;  // every record replayed, no divergence
  const std::optional<Divergence>& first_divergence() const;
  ReplayProgress progress() const;
  // The capture time the replay has reached (the time of the latest record replayed, or under
  // kRecorded the virtual clock); the first record's time before anything happened.
  capture::Timestamp virtual_now() const;
  // The capture time the exchange has reached: the latest record replayed, or the one the replay
  // waits for the daemon to send. It follows the replay's progress only, not how fast it runs (as
  // fast as possible or paced): the clock for the sessions' decisions on time (a fingertip's
  // deadlines and watchdog: LockstepOptions::clock, FingerOptions::clock).
  capture::Timestamp exchange_time() const;
  // Runs before each record is delivered (from the replay's own handler, not inside a session's
  // call): where the sessions check what depends on exchange_time(), e.g. TactileFinger::tick().
  void on_step(std::function<void()> handler);
  // Records left out because their device is not in ReplayOptions::links, per capture::Device.
  const std::array<std::size_t, capture::kDeviceCount>& ignored_records() const;

  explicit ReplaySet(std::shared_ptr<ReplayEngine> engine);

 private:
  std::shared_ptr<ReplayEngine> engine_;
};

// Reads the capture and prepares the replay. Errors (as read_capture's: the file and the packet):
// an unreadable, truncated or corrupted file or packet, timestamps out of order, bytes missing from
// a TCP stream; also a bad option (speed not positive, a device listed twice).
Result<ReplaySet, capture::CaptureError> open_replay(asio::io_context& io,
                                                     const std::filesystem::path& capture,
                                                     const ReplayOptions& options);
// The same from records already read (tests; a capture filtered by the caller). `records.packets`
// gives each record's packet number (empty: 1, 2, ...); `name` stands for the file in errors.
Result<ReplaySet, capture::CaptureError> open_replay(asio::io_context& io, capture::Capture records,
                                                     const ReplayOptions& options,
                                                     std::string name = "records");

// The FRI replay source (see ReplaySet::fri()).
class ReplayDatagrams final : public DatagramSink {
 public:
  using Receiver =
      std::function<void(std::span<const std::uint8_t> datagram,
                         const asio::ip::udp::endpoint& from, Clock::time_point received)>;
  explicit ReplayDatagrams(std::weak_ptr<ReplayEngine> engine, asio::ip::udp::endpoint from);
  // Where the recorded monitoring datagrams go (the session's inject()); starts the replay.
  void attach(Receiver receiver);
  // The replay engine's write answers errors as values; only allocation failure could escape.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  void send_datagram(std::span<const std::uint8_t> datagram) noexcept override;

  // For the engine.
  const Receiver& receiver() const { return receiver_; }
  const asio::ip::udp::endpoint& from() const { return from_; }

 private:
  std::weak_ptr<ReplayEngine> engine_;
  asio::ip::udp::endpoint from_;
  Receiver receiver_;
};

template <class FriClientSession>
void ReplaySet::attach_fri(FriClientSession& session) const {
  ReplayDatagrams* source = fri();
  if (source == nullptr) {
    return;
  }
  session.set_datagram_sink(source);
  source->attach(
      [&session](std::span<const std::uint8_t> datagram, const asio::ip::udp::endpoint& from,
                 Clock::time_point received) { session.inject(datagram, from, received); });
}

// "20 01 00 00" (for reports and tests).
std::string hex_bytes(std::span<const std::uint8_t> bytes);

}  // namespace palpa::transport
