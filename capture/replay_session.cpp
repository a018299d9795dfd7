#include "capture/replay_session.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

// Only the abstract FingerLink interface (header-only, no symbols of palpa_tactile): the replay
// link for a fingertip lock-step session is defined here next to the stream it reads.
#include "drivers/tactile/link.hpp"

namespace palpa::transport {

namespace {

constexpr std::size_t kShownBytes = 16;  // bytes shown either side of a divergence

std::size_t index_of(capture::Device d) {
  return static_cast<std::size_t>(d);
}

std::vector<std::uint8_t> window(std::span<const std::uint8_t> bytes, std::size_t from) {
  if (from >= bytes.size()) {
    return {};
  }
  const std::size_t n = std::min(kShownBytes, bytes.size() - from);
  return {bytes.begin() + static_cast<std::ptrdiff_t>(from),
          bytes.begin() + static_cast<std::ptrdiff_t>(from + n)};
}

}  // namespace

std::string hex_bytes(std::span<const std::uint8_t> bytes) {
  std::string out;
  out.reserve(bytes.size() * 3);
  char buf[4];
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::snprintf(buf, sizeof buf, i == 0 ? "%02x" : " %02x", static_cast<unsigned>(bytes[i]));
    out += buf;
  }
  return out;
}

std::string Divergence::describe() const {
  std::string s =
      std::string(capture::to_string(device)) + " " + capture::to_string(direction) + ": ";
  if (packet == 0) {
    s += "the capture has nothing more for this device";
  } else {
    s += "packet " + std::to_string(packet) + " offset " + std::to_string(offset);
  }
  s += ": expected " + (expected.empty() ? std::string("nothing") : hex_bytes(expected)) +
       ", got " + (got.empty() ? std::string("nothing") : hex_bytes(got));
  if (!detail.empty()) {
    s += " (" + detail + ")";
  }
  return s;
}

std::string ReplayProgress::describe() const {
  std::string s =
      std::to_string(records_done) + " of " + std::to_string(records_total) + " records";
  if (next_packet != 0) {
    s += "; next: packet " + std::to_string(next_packet) + ", " + capture::to_string(next_device) +
         " " + capture::to_string(next_direction);
  }
  return s;
}

// A device's recorded byte stream (or datagrams) as a ByteTransport.
class ReplayStream final : public ByteTransport {
 public:
  ReplayStream(asio::io_context& io, std::weak_ptr<ReplayEngine> engine, capture::Device device,
               std::string name)
      : io_(io), engine_(std::move(engine)), device_(device), name_(std::move(name)) {}

  void close() override;
  bool is_open() const override { return open_; }
  std::string describe() const override {
    return "replay " + std::string(capture::to_string(device_)) + " (" + name_ + ")";
  }
  // Cancels a pending read (operation_aborted), keeps the link open.
  void cancel();

 protected:
  void do_connect(ConnectHandler handler) override;
  void do_read_some(std::span<std::uint8_t> buffer, IoHandler handler) override;
  void do_write(std::span<const std::uint8_t> bytes, IoHandler handler) override;

 private:
  asio::io_context& io_;
  std::weak_ptr<ReplayEngine> engine_;
  capture::Device device_;
  std::string name_;
  bool open_ = false;
};

class ReplayEngine : public std::enable_shared_from_this<ReplayEngine> {
 public:
  struct Entry {
    capture::Record rec;
    std::size_t packet = 0;
    bool done = false;
    std::size_t consumed = 0;  // device → palpad bytes handed to reads so far
  };
  struct Lane {
    bool configured = false;
    bool datagram = false;
    bool serial = false;
    std::vector<std::size_t> to;  // entry indices, palpad → device
    std::size_t to_pos = 0;
    std::size_t to_off = 0;
    std::vector<std::size_t> from;  // entry indices, device → palpad
    std::size_t from_pos = 0;
    std::uint64_t writes = 0;
    std::uint64_t after_capture_writes =
        0;  // writes after the device's whole exchange (not compared)
    // The recorded end of the link was delivered: reads fail with it until the session connects
    // again (which the replay allows only when the capture holds more of this device).
    error_code ended;
    bool reading = false;
    std::span<std::uint8_t> buffer;
    IoHandler handler;
    std::shared_ptr<ReplayStream> stream;
    std::unique_ptr<ReplayDatagrams> fri;
  };

  ReplayEngine(asio::io_context& io, ReplayOptions options, std::string name)
      : io_(io), options_(std::move(options)), name_(std::move(name)), timer_(io) {}

  asio::io_context& io() { return io_; }
  const std::string& name() const { return name_; }
  Lane& lane(capture::Device d) { return lanes_[index_of(d)]; }
  std::vector<Entry>& entries() { return entries_; }
  std::array<std::size_t, capture::kDeviceCount>& ignored() { return ignored_; }

  void start() {
    if (started_) {
      return;
    }
    started_ = true;
    start_steady_ = Clock::now();
    advance();
    schedule_pump();
  }

  void close() {
    if (closed_) {
      return;
    }
    closed_ = true;
    fail_reads(asio::error::operation_aborted);
    end();
  }

  void on_end(std::function<void()> handler) {
    on_end_ = std::move(handler);
    if (ended_ && on_end_) {
      asio::post(io_, [self = shared_from_this()] { self->on_end_(); });
    }
  }

  // Before the first operation: records with nothing to compare pass at once.
  void prepare() {
    for (Lane& l : lanes_) {
      if (l.configured && !l.datagram) {
        skip_empty(l);
      }
    }
  }
  bool stopped() const { return closed_ || divergence_.has_value(); }
  bool finished() const { return finished_ && !divergence_; }
  const std::optional<Divergence>& divergence() const { return divergence_; }
  error_code stop_error() const {
    return divergence_ ? error_code(asio::error::connection_aborted)
                       : error_code(asio::error::operation_aborted);
  }

  ReplayProgress progress() const {
    ReplayProgress p;
    p.records_total = entries_.size();
    p.records_done = done_count_;
    for (std::size_t i = next_; i < entries_.size(); ++i) {
      if (!entries_[i].done) {
        p.next_device = entries_[i].rec.device;
        p.next_direction = entries_[i].rec.direction;
        p.next_packet = entries_[i].packet;
        break;
      }
    }
    return p;
  }

  capture::Timestamp virtual_now() const {
    if (options_.pacing == Pacing::kRecorded && started_ && !entries_.empty()) {
      const auto elapsed =
          std::chrono::duration<double>(Clock::now() - start_steady_).count() * options_.speed;
      return first_time() + std::chrono::nanoseconds(static_cast<std::int64_t>(elapsed * 1e9));
    }
    return last_time_;
  }
  capture::Timestamp exchange_time() const {
    capture::Timestamp t = last_time_;
    if (next_ < entries_.size() && entries_[next_].rec.direction == capture::Direction::kToDevice) {
      t = std::max(t, entries_[next_].rec.time);  // everything before it has happened
    }
    return t;
  }
  void on_step(std::function<void()> handler) { on_step_ = std::move(handler); }
  void set_last_time(capture::Timestamp t) { last_time_ = std::max(last_time_, t); }
  capture::Timestamp first_time() const {
    return entries_.empty() ? capture::Timestamp{} : entries_.front().rec.time;
  }

  // A session's read: served now or when the next record of this device may be delivered.
  void read(capture::Device d, std::span<std::uint8_t> buffer, IoHandler handler) {
    start();
    Lane& l = lane(d);
    if (stopped()) {
      asio::post(io_, [h = std::move(handler), ec = stop_error()] { h(ec, 0); });
      return;
    }
    if (l.reading) {
      asio::post(io_, [h = std::move(handler)] { h(asio::error::in_progress, 0); });
      return;
    }
    if (l.ended) {
      asio::post(io_, [h = std::move(handler), ec = l.ended] { h(ec, 0); });
      return;
    }
    l.reading = true;
    l.buffer = buffer;
    l.handler = std::move(handler);
    schedule_pump();
  }

  void end_of_recording() { recording_ended_ = true; }

  // A session (re)connecting its stream. After the recorded end of the link a connection is
  // refused unless the capture holds more of this device (a reconnection that was recorded).
  error_code connect(capture::Device d) {
    Lane& l = lane(d);
    if (l.ended) {
      skip_empty(l);
      if (l.from_pos == l.from.size() && l.to_pos == l.to.size()) {
        return asio::error::connection_refused;
      }
      l.ended = {};
    }
    return {};
  }

  void cancel_read(capture::Device d) {
    Lane& l = lane(d);
    if (l.reading) {
      l.reading = false;
      asio::post(io_, [h = std::move(l.handler)] { h(asio::error::operation_aborted, 0); });
    }
  }

  // A session's write, checked against the recorded palpad → device bytes. False: a divergence
  // (recorded now) or the replay had stopped.
  bool write(capture::Device d, std::span<const std::uint8_t> bytes) {
    start();
    if (stopped()) {
      return false;
    }
    Lane& l = lane(d);
    ++l.writes;
    if (recording_ended_) {
      return true;  // sent after the recording stopped: nothing to compare with
    }
    const bool ok = l.datagram ? write_datagram(d, l, bytes) : write_stream(d, l, bytes);
    if (!ok) {
      return false;
    }
    advance();
    schedule_pump();
    return true;
  }

 private:
  bool write_stream(capture::Device d, Lane& l, std::span<const std::uint8_t> bytes) {
    skip_empty(l);
    if (l.to_pos == l.to.size() && l.from_pos == l.from.size() && !bytes.empty()) {
      // The device's whole recorded exchange is replayed and a new message starts: it went out
      // after the capture closed. (The sessions' timers run on real time: a fingertip's next
      // request may come before the replay has delivered the last records of the other devices.)
      // Not compared.
      ++l.after_capture_writes;
      return true;
    }
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      skip_empty(l);
      if (l.to_pos == l.to.size()) {
        diverge(d, 0, 0, {}, window(bytes, i),
                "the daemon sent " + std::to_string(bytes.size() - i) +
                    " bytes more than the capture holds");
        return false;
      }
      Entry& e = entries_[l.to[l.to_pos]];
      if (e.rec.bytes[l.to_off] != bytes[i]) {
        // The expected side continues across the following records of this direction.
        std::vector<std::uint8_t> expected;
        std::size_t pos = l.to_pos;
        std::size_t off = l.to_off;
        while (expected.size() < kShownBytes && pos < l.to.size()) {
          const auto& b = entries_[l.to[pos]].rec.bytes;
          if (off < b.size()) {
            expected.push_back(b[off++]);
          } else {
            ++pos;
            off = 0;
          }
        }
        diverge(d, e.packet, l.to_off, std::move(expected), window(bytes, i), {});
        return false;
      }
      if (++l.to_off == e.rec.bytes.size()) {
        complete(e);
        ++l.to_pos;
        l.to_off = 0;
      }
    }
    skip_empty(l);
    return true;
  }

  bool write_datagram(capture::Device d, Lane& l, std::span<const std::uint8_t> bytes) {
    if (l.to_pos == l.to.size()) {
      diverge(
          d, 0, 0, {}, window(bytes, 0),
          "a datagram of " + std::to_string(bytes.size()) + " bytes after the last one recorded");
      return false;
    }
    Entry& e = entries_[l.to[l.to_pos]];
    const auto& want = e.rec.bytes;
    if (want.size() != bytes.size() || !std::equal(want.begin(), want.end(), bytes.begin())) {
      const std::size_t common = std::min(want.size(), bytes.size());
      std::size_t off = 0;
      while (off < common && want[off] == bytes[off]) {
        ++off;
      }
      std::string detail;
      if (want.size() != bytes.size()) {
        detail = "a datagram of " + std::to_string(bytes.size()) + " bytes where " +
                 std::to_string(want.size()) + " were recorded";
      }
      diverge(d, e.packet, off, window(want, off), window(bytes, off), std::move(detail));
      return false;
    }
    complete(e);
    ++l.to_pos;
    return true;
  }

  // A record of no bytes (an empty serial chunk) has nothing to compare: it passes.
  void skip_empty(Lane& l) {
    while (l.to_pos < l.to.size() && l.to_off == 0 && entries_[l.to[l.to_pos]].rec.bytes.empty()) {
      complete(entries_[l.to[l.to_pos]]);
      ++l.to_pos;
    }
  }

  void complete(Entry& e) {
    if (!e.done) {
      e.done = true;
      ++done_count_;
      set_last_time(e.rec.time);
    }
  }

  void diverge(capture::Device d, std::size_t packet, std::size_t offset,
               std::vector<std::uint8_t> expected, std::vector<std::uint8_t> got,
               std::string detail) {
    if (divergence_ || closed_) {
      return;
    }
    divergence_ = Divergence{d,
                             capture::Direction::kToDevice,
                             packet,
                             offset,
                             std::move(expected),
                             std::move(got),
                             std::move(detail)};
    fail_reads(asio::error::connection_aborted);
    end();
  }

  void fail_reads(error_code ec) {
    for (Lane& l : lanes_) {
      if (l.reading) {
        l.reading = false;
        asio::post(io_, [h = std::move(l.handler), ec] { h(ec, 0); });
      }
    }
  }

  void end() {
    if (ended_) {
      return;
    }
    ended_ = true;
    timer_.cancel();
    if (on_end_) {
      asio::post(io_, [self = shared_from_this()] {
        if (self->on_end_) {
          self->on_end_();
        }
      });
    }
  }

  void advance() {
    while (next_ < entries_.size() && entries_[next_].done) {
      ++next_;
    }
    if (next_ == entries_.size() && !finished_ && !stopped()) {
      finished_ = true;
      end();
    }
  }

  void schedule_pump() {
    if (pump_posted_ || stopped()) {
      return;
    }
    pump_posted_ = true;
    asio::post(io_, [self = shared_from_this()] {
      self->pump_posted_ = false;
      self->pump();
    });
  }

  // Whether entry `i` (device → palpad) may be delivered by the ordering rule.
  bool ordered(std::size_t i, const Lane& l) const {
    if (options_.ordering == Ordering::kGlobal) {
      return i == next_;
    }
    return l.to_pos == l.to.size() || l.to[l.to_pos] > i;
  }

  // Delivers the next record that may be delivered, or arms the pacing timer for the first one that
  // must wait. One delivery per pump: what the session's handler does with it (and posts) runs
  // before the next record is delivered, as it did when the capture was taken; other handlers (the
  // sessions' timers) get their turn in between.
  void pump() {
    if (stopped() || !started_) {
      return;
    }
    if (on_step_) {
      on_step_();
      if (stopped()) {
        return;
      }
    }
    std::optional<Clock::time_point> wake;
    for (std::size_t di = 0; di < lanes_.size() && !stopped(); ++di) {
      Lane& l = lanes_[di];
      if (!l.configured || l.from_pos == l.from.size()) {
        continue;
      }
      const std::size_t i = l.from[l.from_pos];
      if (!ordered(i, l)) {
        continue;
      }
      if (options_.pacing == Pacing::kRecorded) {
        const auto due =
            start_steady_ +
            std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                std::chrono::duration<double>(entries_[i].rec.time - first_time()).count() /
                options_.speed));
        if (Clock::now() < due) {
          wake = wake ? std::min(*wake, due) : due;
          continue;
        }
      }
      if (l.fri) {
        if (!l.fri->receiver()) {
          continue;
        }
        deliver_datagram(static_cast<capture::Device>(di), l, i);
      } else {
        if (!l.reading) {
          continue;
        }
        deliver_bytes(l, i);
      }
      advance();
      schedule_pump();
      return;
    }
    if (!stopped() && wake) {
      timer_.expires_at(*wake);
      timer_.async_wait([self = shared_from_this()](error_code ec) {
        if (!ec) {
          self->pump();
        }
      });
    }
  }

  void deliver_bytes(Lane& l, std::size_t i) {
    Entry& e = entries_[i];
    if (e.rec.end != capture::LinkEnd::kNone) {
      // The link ended here: the pending read fails as the session's read failed when recorded.
      complete(e);
      ++l.from_pos;
      if (e.rec.end == capture::LinkEnd::kClosed) {
        l.ended = asio::error::eof;
      } else if (l.serial) {
        l.ended = error_code(EIO, asio::error::get_system_category());
      } else {
        l.ended = asio::error::connection_reset;
      }
      l.reading = false;
      asio::post(io_, [h = std::move(l.handler), ec = l.ended] { h(ec, 0); });
      return;
    }
    const std::size_t left = e.rec.bytes.size() - e.consumed;
    const std::size_t n = std::min(left, l.buffer.size());
    if (n > 0) {
      std::memcpy(l.buffer.data(), e.rec.bytes.data() + e.consumed, n);
    }
    // A datagram is read whole or cut, never in parts (as recvfrom does).
    e.consumed = l.datagram ? e.rec.bytes.size() : e.consumed + n;
    if (e.consumed == e.rec.bytes.size()) {
      complete(e);
      ++l.from_pos;
    }
    if (n == 0 && !l.datagram) {
      return;  // an empty serial chunk: nothing to hand over, the read stays pending
    }
    l.reading = false;
    asio::post(io_, [h = std::move(l.handler), n] { h(error_code{}, n); });
  }

  void deliver_datagram(capture::Device d, Lane& l, std::size_t i) {
    Entry& e = entries_[i];
    complete(e);
    ++l.from_pos;
    const std::uint64_t writes = l.writes;
    l.fri->receiver()(e.rec.bytes, l.fri->from(), Clock::now());
    if (stopped() || l.writes != writes) {
      return;
    }
    // The session answers inside its receive handler (docs/architecture.md): a recorded answer that
    // follows this datagram directly and did not come now never will.
    const bool answer_expected = l.to_pos < l.to.size() && (l.from_pos == l.from.size() ||
                                                            l.to[l.to_pos] < l.from[l.from_pos]);
    if (answer_expected) {
      const Entry& want = entries_[l.to[l.to_pos]];
      diverge(d, want.packet, 0, window(want.rec.bytes, 0), {},
              "no answer to the datagram of packet " + std::to_string(e.packet));
    }
  }

  asio::io_context& io_;
  ReplayOptions options_;
  std::string name_;
  asio::steady_timer timer_;
  std::vector<Entry> entries_;
  std::array<Lane, capture::kDeviceCount> lanes_;
  std::array<std::size_t, capture::kDeviceCount> ignored_{};
  std::size_t next_ = 0;
  std::size_t done_count_ = 0;
  bool started_ = false;
  bool pump_posted_ = false;
  bool recording_ended_ = false;
  bool closed_ = false;
  bool ended_ = false;
  bool finished_ = false;
  Clock::time_point start_steady_{};
  capture::Timestamp last_time_{};
  std::optional<Divergence> divergence_;
  std::function<void()> on_end_;
  std::function<void()> on_step_;
};

void ReplayStream::close() {
  open_ = false;
  if (auto e = engine_.lock()) {
    e->cancel_read(device_);
  }
}

void ReplayStream::cancel() {
  if (auto e = engine_.lock()) {
    e->cancel_read(device_);
  }
}

void ReplayStream::do_connect(ConnectHandler handler) {
  auto e = engine_.lock();
  if (!e || e->stopped()) {
    const error_code ec = e ? e->stop_error() : error_code(asio::error::operation_aborted);
    asio::post(io_, [h = std::move(handler), ec] { h(ec); });
    return;
  }
  e->cancel_read(device_);
  e->start();
  if (const error_code refused = e->connect(device_)) {
    open_ = false;
    asio::post(io_, [h = std::move(handler), refused] { h(refused); });
    return;
  }
  open_ = true;
  asio::post(io_, [h = std::move(handler)] { h(error_code{}); });
}

void ReplayStream::do_read_some(std::span<std::uint8_t> buffer, IoHandler handler) {
  auto e = engine_.lock();
  if (!e || !open_) {
    asio::post(io_, [h = std::move(handler)] { h(asio::error::not_connected, 0); });
    return;
  }
  e->read(device_, buffer, std::move(handler));
}

void ReplayStream::do_write(std::span<const std::uint8_t> bytes, IoHandler handler) {
  auto e = engine_.lock();
  if (!e || !open_) {
    asio::post(io_, [h = std::move(handler)] { h(asio::error::not_connected, 0); });
    return;
  }
  if (!e->write(device_, bytes)) {
    asio::post(io_, [h = std::move(handler), ec = e->stop_error()] { h(ec, 0); });
    return;
  }
  asio::post(io_, [h = std::move(handler), n = bytes.size()] { h(error_code{}, n); });
}

namespace {

// A fingertip link over the replay stream. flush() drops nothing: the capture holds only bytes the
// session did read, so bytes a real flush discarded were never recorded.
class ReplayFingerLink final : public tactile::FingerLink {
 public:
  explicit ReplayFingerLink(std::shared_ptr<ReplayStream> stream) : stream_(std::move(stream)) {}
  void async_open(std::function<void(Status)> handler) override {
    stream_->async_connect([h = std::move(handler)](error_code ec) {
      if (ec) {
        h(fail("replay: " + ec.message()));
      } else {
        h(Status{});
      }
    });
  }
  void async_write(std::span<const std::uint8_t> bytes, tactile::IoHandler handler) override {
    stream_->async_write(bytes, std::move(handler));
  }
  void async_read_some(std::span<std::uint8_t> bytes, tactile::IoHandler handler) override {
    stream_->async_read_some(bytes, std::move(handler));
  }
  void cancel() override { stream_->cancel(); }
  void flush() override {}
  void close() override { stream_->close(); }
  bool is_open() const override { return stream_->is_open(); }
  std::string describe() const override { return stream_->describe(); }

 private:
  std::shared_ptr<ReplayStream> stream_;
};

}  // namespace

ReplayDatagrams::ReplayDatagrams(std::weak_ptr<ReplayEngine> engine, asio::ip::udp::endpoint from)
    : engine_(std::move(engine)), from_(std::move(from)) {}

void ReplayDatagrams::attach(Receiver receiver) {
  receiver_ = std::move(receiver);
  if (auto e = engine_.lock()) {
    e->start();
  }
}

// the replay engine's write answers errors as values; only allocation failure could escape.
// NOLINTNEXTLINE(bugprone-exception-escape)
void ReplayDatagrams::send_datagram(std::span<const std::uint8_t> datagram) noexcept {
  if (auto e = engine_.lock()) {
    (void)e->write(capture::Device::kFri, datagram);
  }
}

ReplaySet::ReplaySet(std::shared_ptr<ReplayEngine> engine) : engine_(std::move(engine)) {}

std::shared_ptr<ByteTransport> ReplaySet::stream(capture::Device device) const {
  return engine_->lane(device).stream;
}

std::unique_ptr<tactile::FingerLink> ReplaySet::finger_link(capture::Device device) const {
  auto s = engine_->lane(device).stream;
  if (!s || (device != capture::Device::kFinger1 && device != capture::Device::kFinger2)) {
    return nullptr;
  }
  return std::make_unique<ReplayFingerLink>(std::move(s));
}

ReplayDatagrams* ReplaySet::fri() const {
  return engine_->lane(capture::Device::kFri).fri.get();
}
void ReplaySet::start() {
  engine_->start();
}
void ReplaySet::close() {
  engine_->close();
}
void ReplaySet::recording_ended() {
  engine_->end_of_recording();
}
void ReplaySet::on_end(std::function<void()> handler) {
  engine_->on_end(std::move(handler));
}
bool ReplaySet::finished() const {
  return engine_->finished();
}
const std::optional<Divergence>& ReplaySet::first_divergence() const {
  return engine_->divergence();
}
ReplayProgress ReplaySet::progress() const {
  return engine_->progress();
}
capture::Timestamp ReplaySet::virtual_now() const {
  return engine_->virtual_now();
}
capture::Timestamp ReplaySet::exchange_time() const {
  return engine_->exchange_time();
}
void ReplaySet::on_step(std::function<void()> handler) {
  engine_->on_step(std::move(handler));
}
const std::array<std::size_t, capture::kDeviceCount>& ReplaySet::ignored_records() const {
  return engine_->ignored();
}

Result<ReplaySet, capture::CaptureError> open_replay(asio::io_context& io, capture::Capture records,
                                                     const ReplayOptions& options,
                                                     std::string name) {
  auto bad = [&](std::string message) {
    return fail(capture::CaptureError{0, std::move(message), name});
  };
  if (!std::isfinite(options.speed) || options.speed <= 0.0) {
    return bad("replay speed must be a positive factor");
  }
  if (!records.packets.empty() && records.packets.size() != records.records.size()) {
    return bad("replay: " + std::to_string(records.packets.size()) + " packet numbers for " +
               std::to_string(records.records.size()) + " records");
  }
  auto engine = std::make_shared<ReplayEngine>(io, options, name);
  for (const capture::DeviceLink& link : options.links) {
    auto& lane = engine->lane(link.device);
    if (lane.configured) {
      return bad(std::string("replay: ") + capture::to_string(link.device) +
                 " is configured twice");
    }
    lane.configured = true;
    lane.datagram = link.link == capture::Link::kUdp;
    lane.serial = link.link == capture::Link::kSerial;
    if (link.device == capture::Device::kFri) {
      if (link.link != capture::Link::kUdp) {
        return bad("replay: FRI runs over UDP (protocols.md §3.1)");
      }
      asio::ip::address_v4::bytes_type a{};
      std::copy(link.remote.address.begin(), link.remote.address.end(), a.begin());
      lane.fri = std::make_unique<ReplayDatagrams>(
          engine, asio::ip::udp::endpoint(asio::ip::address_v4(a), link.remote.port));
    } else {
      lane.stream = std::make_shared<ReplayStream>(io, engine, link.device, name);
    }
  }
  auto& entries = engine->entries();
  entries.reserve(records.records.size());
  for (std::size_t k = 0; k < records.records.size(); ++k) {
    capture::Record& r = records.records[k];
    const std::size_t packet = records.packets.empty() ? k + 1 : records.packets[k];
    if (!entries.empty() && r.time < entries.back().rec.time) {
      return fail(capture::CaptureError{
          packet,
          "packet " + std::to_string(packet) + ": timestamp earlier than the record before it",
          name});
    }
    auto& lane = engine->lane(r.device);
    if (!lane.configured) {
      ++engine->ignored()[index_of(r.device)];
      continue;
    }
    const std::size_t i = entries.size();
    (r.direction == capture::Direction::kToDevice ? lane.to : lane.from).push_back(i);
    entries.push_back(ReplayEngine::Entry{std::move(r), packet, false, 0});
  }
  engine->set_last_time(engine->first_time());
  engine->prepare();
  return ReplaySet(std::move(engine));
}

Result<ReplaySet, capture::CaptureError> open_replay(asio::io_context& io,
                                                     const std::filesystem::path& capture,
                                                     const ReplayOptions& options) {
  auto loaded = capture::load_capture(capture, capture::ReadOptions{options.links});
  if (!loaded) {
    return fail(std::move(loaded).error());
  }
  return open_replay(io, std::move(loaded).value(), options, capture.string());
}

}  // namespace palpa::transport
