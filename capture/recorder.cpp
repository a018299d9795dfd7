#include "capture/recorder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <optional>
#include <thread>

#include "capture/packet.hpp"
#include "capture/pcapng.hpp"
#include "palpa/bounded_queue.hpp"
#include "palpa/errno_text.hpp"
#include "palpa/leave_realtime.hpp"

namespace palpa::capture {
namespace {

struct Slot {
  std::int64_t time_ns = 0;
  std::uint64_t stream_offset = 0;  // of the first byte in its device/direction's byte stream
  std::uint16_t size = 0;
  Device device = Device::kFri;
  Direction direction = Direction::kToDevice;
  LinkEnd end = LinkEnd::kNone;  // not kNone: the link's end (size 0)
  std::array<std::uint8_t, kSlotBytes> data;
};

// Initial sequence numbers of the synthetic TCP connections: fixed, so a capture of the same
// exchange is the same file.
constexpr std::uint32_t kIsnLocal = 0x10000000;
constexpr std::uint32_t kIsnRemote = 0x20000000;

// One synthetic TCP connection at a time per device; after its end (FIN, RST) the next bytes open
// another. Index 0: palpad → device (palpad's sequence numbers), 1: device → palpad.
struct TcpState {
  bool open = false;
  std::uint64_t end[2] = {0, 0};   // stream offset after the last byte written, per direction
  std::uint32_t base[2] = {0, 0};  // this connection's sequence number of stream offset 0
  std::uint32_t fin[2] = {0, 0};   // 1 once this direction's FIN went out (it takes a number)
  bool used = false;               // a connection was opened before
};

}  // namespace

struct Recorder::Impl {
  explicit Impl(RecorderOptions o) : options(std::move(o)), queue(options.queue_slots) {}

  RecorderOptions options;
  BoundedQueue<Slot> queue;
  std::atomic<std::uint64_t> stream_offset[kDeviceCount][2] = {};

  std::atomic<std::uint64_t> records{0}, packets_written{0}, bytes_written{0},
      dropped_queue_full{0}, dropped_size_limit{0}, dropped_write_error{0}, write_errors{0},
      clamped{0};
  std::atomic<int> last_errno{0};
  std::atomic<bool> size_limit_reached{false};

  std::thread writer;
  std::mutex wake_mutex;
  std::condition_variable wake;
  bool stopping = false;              // under wake_mutex
  std::string note;                   // under wake_mutex: annotate()'s comment, not taken yet
  bool closed = false;                // close() already ran (caller's thread)
  std::atomic<bool> accepting{true};  // false from close() on: record() refuses
  std::optional<Error> first_error;   // writer thread until joined

  // Writer thread only.
  int fd = -1;
  std::vector<std::uint8_t> out;  // blocks waiting for the next write
  std::uint64_t committed = 0;    // bytes known to be in the file
  std::uint64_t out_packets = 0;  // packets in `out`
  bool failed = false;
  std::int64_t last_time_ns = 0;
  std::string comment;  // for the next packet written
  std::array<std::optional<DeviceLink>, kDeviceCount> links{};
  std::array<TcpState, kDeviceCount> tcp{};
  std::array<std::array<std::uint16_t, 2>, kDeviceCount> ip_id{};
  std::array<std::uint8_t, kSlotBytes + kMaxFrameHeaderBytes> frame{};

  // Appends a packet block unless it would pass max_bytes; false once the limit is reached.
  bool add_packet(std::uint32_t interface_id, std::int64_t time_ns,
                  std::span<const std::uint8_t> data) {
    const std::size_t comment_bytes = std::min<std::size_t>(comment.size(), 0xFFFF);
    const std::uint64_t size = pcapng::packet_block_size(data.size(), comment_bytes);
    if (committed + out.size() + size > options.max_bytes) {
      size_limit_reached = true;
      return false;
    }
    pcapng::append_packet_block(out, interface_id, static_cast<std::uint64_t>(time_ns), data,
                                comment);
    comment.clear();
    ++out_packets;
    return true;
  }

  void write_slot(const Slot& s) {
    if (failed) {
      ++dropped_write_error;
      return;
    }
    if (size_limit_reached) {
      ++dropped_size_limit;
      return;
    }
    std::int64_t t = s.time_ns;
    if (t < last_time_ns) {
      t = last_time_ns;  // the file stays in time order, which readers require
      ++clamped;
    }
    last_time_ns = t;
    const auto dev = static_cast<std::size_t>(s.device);
    const auto dir = static_cast<std::size_t>(s.direction);
    const std::span<const std::uint8_t> payload(s.data.data(), s.size);
    const std::optional<DeviceLink>& link = links[dev];
    bool ok = true;
    if (!link || link->link == Link::kSerial) {
      const std::size_t n = s.end != LinkEnd::kNone
                                ? build_serial_close(frame, s.device, s.direction, s.end)
                                : build_serial_record(frame, s.device, s.direction, payload);
      ok = add_packet(pcapng::kSerialInterface, t, {frame.data(), n});
    } else if (link->link == Link::kUdp && s.end != LinkEnd::kNone) {
      // A datagram link has no end to write (record_end() does not queue one).
    } else {
      const bool to_device = s.direction == Direction::kToDevice;
      const Endpoint& src = to_device ? link->local : link->remote;
      const Endpoint& dst = to_device ? link->remote : link->local;
      if (link->link == Link::kUdp) {
        const std::size_t n = build_udp_frame(frame, src, dst, ip_id[dev][dir]++, payload);
        ok = add_packet(pcapng::kNetworkInterface, t, {frame.data(), n});
      } else {
        TcpState& st = tcp[dev];
        if (s.end != LinkEnd::kNone) {
          ok = write_tcp_end(st, *link, dev, dir, t, s.end);
        } else {
          if (!st.open) {
            ok = write_tcp_open(st, *link, dev, t);
          }
          TcpFields f;
          f.seq = st.base[dir] + static_cast<std::uint32_t>(s.stream_offset);
          f.ack = ack_of(st, 1 - dir);
          f.flags = kTcpAck | kTcpPsh;
          st.end[dir] = std::max(st.end[dir], s.stream_offset + s.size);
          const std::size_t n = build_tcp_frame(frame, src, dst, ip_id[dev][dir]++, f, payload);
          ok = ok && add_packet(pcapng::kNetworkInterface, t, {frame.data(), n});
        }
      }
    }
    if (!ok) {
      ++dropped_size_limit;
    }
  }

  // What a segment from the other side acknowledges: everything of direction `d` (and its FIN).
  static std::uint32_t ack_of(const TcpState& st, std::size_t d) {
    return st.base[d] + static_cast<std::uint32_t>(st.end[d]) + st.fin[d];
  }

  // A synthetic handshake, so that Wireshark sees the connection from its start and follows the
  // stream (palpad is the client: protocols.md §1.1). A later connection's sequence numbers start
  // past the previous one's, so the stream offsets keep counting across reconnections.
  bool write_tcp_open(TcpState& st, const DeviceLink& link, std::size_t dev, std::int64_t t) {
    std::uint32_t isn[2] = {kIsnLocal, kIsnRemote};
    if (st.used) {
      for (std::size_t d = 0; d < 2; ++d) {
        isn[d] = ack_of(st, d);
      }
    }
    st.used = true;
    st.open = true;
    for (std::size_t d = 0; d < 2; ++d) {
      st.base[d] = isn[d] + 1 - static_cast<std::uint32_t>(st.end[d]);
      st.fin[d] = 0;
    }
    const std::size_t n1 =
        build_tcp_frame(frame, link.local, link.remote, ip_id[dev][0]++, {isn[0], 0, kTcpSyn}, {});
    bool ok = add_packet(pcapng::kNetworkInterface, t, {frame.data(), n1});
    const std::size_t n2 = build_tcp_frame(frame, link.remote, link.local, ip_id[dev][1]++,
                                           {isn[1], isn[0] + 1, kTcpSyn | kTcpAck}, {});
    ok = ok && add_packet(pcapng::kNetworkInterface, t, {frame.data(), n2});
    const std::size_t n3 = build_tcp_frame(frame, link.local, link.remote, ip_id[dev][0]++,
                                           {isn[0] + 1, isn[1] + 1, kTcpAck}, {});
    return ok && add_packet(pcapng::kNetworkInterface, t, {frame.data(), n3});
  }

  // The end of the connection from side `dir`: an RST, or a FIN. After the device's FIN palpad's
  // session closes its end at once (wsg50 and fingertip sessions both do), so its FIN and the
  // device's last ACK follow at the same time and Wireshark sees the connection closed.
  bool write_tcp_end(TcpState& st, const DeviceLink& link, std::size_t dev, std::size_t dir,
                     std::int64_t t, LinkEnd end) {
    if (!st.open) {
      return true;  // no connection (nothing was written on it): nothing to end
    }
    st.open = false;
    const Endpoint* ends[2] = {&link.local, &link.remote};  // the sender of direction 0, 1
    auto segment = [&](std::size_t d, std::uint8_t flags) {
      TcpFields f{st.base[d] + static_cast<std::uint32_t>(st.end[d]) + st.fin[d], ack_of(st, 1 - d),
                  flags};
      if ((flags & kTcpFin) != 0) {
        st.fin[d] = 1;
      }
      const std::size_t n = build_tcp_frame(frame, *ends[d], *ends[1 - d], ip_id[dev][d]++, f, {});
      return add_packet(pcapng::kNetworkInterface, t, {frame.data(), n});
    };
    if (end == LinkEnd::kReset) {
      return segment(dir, kTcpRst | kTcpAck);
    }
    bool ok = segment(dir, kTcpFin | kTcpAck);
    if (dir == 1) {
      ok = ok && segment(0, kTcpFin | kTcpAck);
      ok = ok && segment(1, kTcpAck);
    }
    return ok;
  }

  void note_error(std::string message, int err) {
    ++write_errors;
    last_errno = err;
    if (!first_error) {
      first_error = Error{std::move(message)};
    }
  }

  void flush_out() {
    std::size_t done = 0;
    while (!failed && done < out.size()) {
      const ssize_t n = ::write(fd, out.data() + done, out.size() - done);
      if (n < 0 && errno == EINTR) {
        continue;
      }
      if (n <= 0) {
        const int err = n < 0 ? errno : EIO;
        note_error("capture " + options.path.string() + ": write failed: " + palpa::errno_text(err),
                   err);
        failed = true;
        // Cut a partly written block off, so the file stays readable up to the last whole one.
        if (::ftruncate(fd, static_cast<off_t>(committed)) != 0) {
          // Nothing more to do: the reader reports the truncated block.
        }
        break;
      }
      done += static_cast<std::size_t>(n);
    }
    if (!failed) {
      committed += out.size();
      bytes_written = committed;
      packets_written += out_packets;
    } else {
      dropped_write_error += out_packets;
    }
    out_packets = 0;
    out.clear();
  }

  void drain() {
    {
      std::lock_guard lock(wake_mutex);
      if (!note.empty()) {
        comment = std::move(note);
        note.clear();
      }
    }
    while (queue.try_pop([&](const Slot& s) { write_slot(s); })) {
      if (out.size() > (std::size_t{1} << 20)) {
        flush_out();
      }
    }
    if (!out.empty()) {
      flush_out();
    }
  }

  void run() {
    for (;;) {
      bool stop = false;
      {
        std::unique_lock lock(wake_mutex);
        wake.wait_for(lock, options.drain_period, [&] { return stopping; });
        stop = stopping;
      }
      drain();
      if (stop) {
        return;
      }
    }
  }
};

Recorder::Recorder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Recorder::~Recorder() {
  (void)close();
}

Result<std::unique_ptr<Recorder>> Recorder::open(RecorderOptions options) {
  const std::string where = "capture " + options.path.string() + ": ";
  if (options.queue_slots < 2) {
    return fail(where + "queue_slots must be at least 2");
  }
  for (std::size_t i = 0; i < options.links.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (options.links[i].device == options.links[j].device) {
        return fail(where + "device " + to_string(options.links[i].device) + " listed twice");
      }
    }
  }
  auto impl = std::make_unique<Impl>(std::move(options));
  for (const DeviceLink& l : impl->options.links) {
    impl->links[static_cast<std::size_t>(l.device)] = l;
  }
  pcapng::append_header(impl->out);
  if (impl->out.size() > impl->options.max_bytes) {
    return fail(where + "max_bytes " + std::to_string(impl->options.max_bytes) +
                " is smaller than the file header (" + std::to_string(impl->out.size()) +
                " bytes)");
  }
  impl->fd = ::open(impl->options.path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (impl->fd < 0) {
    return fail(where + palpa::errno_text(errno));
  }
  // The header is written by the writer thread with everything else: a full disk is then one
  // counted error, the same at the start of a run as in its middle.
  Impl* raw = impl.get();
  impl->writer = std::thread([raw] {
    palpa::leave_realtime();
    raw->run();
  });
  return std::unique_ptr<Recorder>(new Recorder(std::move(impl)));
}

bool Recorder::record(Device device, Direction direction, Timestamp time,
                      std::span<const std::uint8_t> bytes) noexcept {
  Impl& m = *impl_;
  const auto dev = static_cast<std::size_t>(device);
  const auto dir = static_cast<std::size_t>(direction);
  if (dev >= kDeviceCount || dir > 1 || !m.accepting.load(std::memory_order_relaxed)) {
    ++m.dropped_queue_full;
    return false;
  }
  const std::int64_t t = time.time_since_epoch().count();
  bool all = true;
  std::size_t done = 0;
  do {
    const std::size_t n = std::min(kSlotBytes, bytes.size() - done);
    // The offset advances even for bytes the queue refuses: the file then shows the gap.
    const std::uint64_t offset = m.stream_offset[dev][dir].fetch_add(n, std::memory_order_relaxed);
    all = m.queue.try_push([&](Slot& s) {
      s.time_ns = t;
      s.stream_offset = offset;
      s.size = static_cast<std::uint16_t>(n);
      s.device = device;
      s.direction = direction;
      s.end = LinkEnd::kNone;
      if (n > 0) {
        std::memcpy(s.data.data(), bytes.data() + done, n);
      }
    }) && all;
    done += n;
  } while (done < bytes.size());
  ++(all ? m.records : m.dropped_queue_full);
  return all;
}

bool Recorder::record_end(Device device, Direction direction, Timestamp time,
                          LinkEnd end) noexcept {
  Impl& m = *impl_;
  const auto dev = static_cast<std::size_t>(device);
  const auto dir = static_cast<std::size_t>(direction);
  if (end == LinkEnd::kNone || dev >= kDeviceCount || dir > 1) {
    return false;
  }
  if (m.links[dev] && m.links[dev]->link == Link::kUdp) {
    return false;
  }
  if (!m.accepting.load(std::memory_order_relaxed)) {
    ++m.dropped_queue_full;
    return false;
  }
  const std::uint64_t offset = m.stream_offset[dev][dir].load(std::memory_order_relaxed);
  const bool ok = m.queue.try_push([&](Slot& s) {
    s.time_ns = time.time_since_epoch().count();
    s.stream_offset = offset;
    s.size = 0;
    s.device = device;
    s.direction = direction;
    s.end = end;
  });
  ++(ok ? m.records : m.dropped_queue_full);
  return ok;
}

Status Recorder::close() {
  Impl& m = *impl_;
  if (m.closed) {
    return m.first_error ? Status(fail(*m.first_error)) : Status();
  }
  m.closed = true;
  m.accepting = false;
  {
    std::lock_guard lock(m.wake_mutex);
    m.stopping = true;
  }
  m.wake.notify_one();
  if (m.writer.joinable()) {
    m.writer.join();
  }
  if (m.fd >= 0) {
    if (!m.failed && ::fsync(m.fd) != 0 && errno != EINVAL) {
      m.note_error(
          "capture " + m.options.path.string() + ": fsync failed: " + palpa::errno_text(errno),
          errno);
    }
    if (::close(m.fd) != 0 && !m.failed) {
      m.note_error(
          "capture " + m.options.path.string() + ": close failed: " + palpa::errno_text(errno),
          errno);
    }
    m.fd = -1;
  }
  return m.first_error ? Status(fail(*m.first_error)) : Status();
}

void Recorder::annotate(std::string comment) {
  std::lock_guard lock(impl_->wake_mutex);
  impl_->note = std::move(comment);
}

RecorderStats Recorder::stats() const {
  const Impl& m = *impl_;
  RecorderStats s;
  s.records = m.records.load();
  s.packets_written = m.packets_written.load();
  s.bytes_written = m.bytes_written.load();
  s.dropped_queue_full = m.dropped_queue_full.load();
  s.dropped_size_limit = m.dropped_size_limit.load();
  s.dropped_write_error = m.dropped_write_error.load();
  s.write_errors = m.write_errors.load();
  s.last_errno = m.last_errno.load();
  s.size_limit_reached = m.size_limit_reached.load();
  s.timestamps_clamped = m.clamped.load();
  return s;
}

const std::filesystem::path& Recorder::path() const {
  return impl_->options.path;
}

}  // namespace palpa::capture
