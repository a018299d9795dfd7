#include "tools/sim/tactile/finger_emulator.hpp"

#include "drivers/tactile/frame_codec.hpp"
#include "drivers/transport/tcp_congestion.hpp"
#include "palpa/errno_text.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <utility>

namespace palpa::sim::tactile {

namespace tt = palpa::tactile;

// One byte stream the emulator answers on (the pty master or one TCP connection).
class FingerEmulator::Port {
 public:
  Port() = default;
  Port(const Port&) = delete;
  Port& operator=(const Port&) = delete;
  virtual ~Port() = default;
  virtual void start() = 0;
  virtual void close() = 0;
  virtual bool open() const = 0;
};

template <class Stream>
class FingerEmulator::StreamPort final : public FingerEmulator::Port,
                                         public std::enable_shared_from_this<StreamPort<Stream>> {
 public:
  StreamPort(std::weak_ptr<FingerEmulator> owner, Stream stream)
      : owner_(std::move(owner)), stream_(std::move(stream)) {}

  void start() override {
    error_code ignored;
    stream_.non_blocking(true, ignored);  // flush() writes at once and must never block
    read();
  }
  void close() override {
    error_code ec;
    stream_.close(ec);
  }
  bool open() const override { return stream_.is_open(); }

 private:
  void read() {
    stream_.async_read_some(asio::buffer(in_),
                            [self = this->shared_from_this()](error_code ec, std::size_t n) {
                              auto owner = self->owner_.lock();
                              if (ec || !owner || owner->closed_) {
                                self->close();
                                return;
                              }
                              owner->answer(self->in_.data(), n, self->pending_);
                              self->flush();
                              self->read();
                            });
  }

  // An answer goes out at once when the stream takes it (one on loopback or a pty always does):
  // in the turn it is made, so in lockstep before the tick's monitoring message (docs/sim.md
  // "--lockstep"), as the WSG 50's frames do. Only what the stream does not take waits for an
  // asynchronous write.
  void flush() {
    if (writing_ || pending_.empty()) {
      return;
    }
    error_code now_ec;
    const std::size_t n = stream_.write_some(asio::buffer(pending_), now_ec);
    if (!now_ec && n == pending_.size()) {
      pending_.clear();
      return;
    }
    if (now_ec && now_ec != asio::error::would_block && now_ec != asio::error::try_again) {
      close();
      return;
    }
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
    writing_ = true;
    out_.swap(pending_);
    pending_.clear();
    asio::async_write(stream_, asio::buffer(out_),
                      [self = this->shared_from_this()](error_code ec, std::size_t) {
                        self->writing_ = false;
                        self->out_.clear();
                        if (ec) {
                          self->close();
                          return;
                        }
                        self->flush();
                      });
  }

  std::weak_ptr<FingerEmulator> owner_;
  Stream stream_;
  std::array<std::uint8_t, 64> in_{};
  std::vector<std::uint8_t> pending_;
  std::vector<std::uint8_t> out_;
  bool writing_ = false;
};

Result<std::shared_ptr<FingerEmulator>> FingerEmulator::create(
    asio::io_context& io, FingerModel model, std::shared_ptr<WrenchSource> source,
    std::shared_ptr<const SimClock> clock, EmulatorOptions options) {
  std::shared_ptr<FingerEmulator> emulator(new FingerEmulator(
      io, std::move(model), std::move(source), std::move(clock), std::move(options)));
  if (emulator->options_.pty) {
    if (Status s = emulator->open_pty(); !s) {
      emulator->close();
      return fail(s.error());
    }
  }
  if (emulator->options_.tcp) {
    if (Status s = emulator->open_tcp(); !s) {
      emulator->close();
      return fail(s.error());
    }
  }
  for (auto& port : emulator->ports_) {
    port->start();
  }
  if (emulator->options_.tcp) {
    emulator->accept();
  }
  return emulator;
}

FingerEmulator::FingerEmulator(asio::io_context& io, FingerModel model,
                               std::shared_ptr<WrenchSource> source,
                               std::shared_ptr<const SimClock> clock, EmulatorOptions options)
    : io_(io),
      model_(std::move(model)),
      source_(std::move(source)),
      clock_(std::move(clock)),
      options_(std::move(options)),
      acceptor_(io) {}

FingerEmulator::~FingerEmulator() {
  if (slave_fd_ >= 0) {
    ::close(slave_fd_);
  }
}

Status FingerEmulator::open_pty() {
  // Raw from the start: with echo on, the pty would send the requests back to the master.
  termios raw{};
  ::cfmakeraw(&raw);
  raw.c_cflag |= CLOCAL | CREAD;
  raw.c_cc[VMIN] = 1;
  raw.c_cc[VTIME] = 0;
  int master = -1;
  if (::openpty(&master, &slave_fd_, nullptr, &raw, nullptr) != 0) {
    return fail(options_.name + ": openpty: " + palpa::errno_text(errno));
  }
  ::fcntl(master, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave_fd_, F_SETFD, FD_CLOEXEC);
  // ttyname_r, not ttyname: the emulators of both fingers start on their own threads.
  std::array<char, 256> name{};
  slave_name_ = ::ttyname_r(slave_fd_, name.data(), name.size()) == 0 ? name.data() : "";
  if (!options_.pty_link.empty()) {
    ::unlink(options_.pty_link.c_str());
    if (::symlink(slave_name_.c_str(), options_.pty_link.c_str()) != 0) {
      const int e = errno;
      ::close(master);
      return fail(options_.name + ": symlink " + options_.pty_link + ": " + palpa::errno_text(e));
    }
  }
  asio::posix::stream_descriptor stream(io_);
  error_code ec;
  stream.assign(master, ec);
  if (ec) {
    ::close(master);
    return fail(options_.name + ": pty: " + ec.message());
  }
  ports_.push_back(std::make_shared<StreamPort<asio::posix::stream_descriptor>>(weak_from_this(),
                                                                                std::move(stream)));
  return {};
}

Status FingerEmulator::open_tcp() {
  error_code ec;
  const auto address = asio::ip::make_address(options_.tcp_address, ec);
  if (ec) {
    return fail(options_.name + ": tcp address " + options_.tcp_address + ": " + ec.message());
  }
  const asio::ip::tcp::endpoint endpoint(address, options_.tcp_port);
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec) {
    acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
  }
  if (!ec) {
    acceptor_.bind(endpoint, ec);
  }
  if (!ec) {
    acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  }
  if (ec) {
    return fail(options_.name + ": tcp " + options_.tcp_address + ":" +
                std::to_string(options_.tcp_port) + ": " + ec.message());
  }
  port_ = acceptor_.local_endpoint(ec).port();
  return {};
}

void FingerEmulator::accept() {
  acceptor_.async_accept([weak = weak_from_this()](error_code ec, asio::ip::tcp::socket socket) {
    auto self = weak.lock();
    if (!self || self->closed_ || ec) {
      return;
    }
    error_code ignored;
    socket.set_option(asio::ip::tcp::no_delay(true), ignored);
    // Frames leave at once, not on a pacing timer (tcp_congestion.hpp); without it the link still
    // works, only its order with the FRI datagrams is looser.
    (void)palpa::transport::use_device_congestion_control(socket.native_handle());
    ++self->stats_.connections;
    auto port = std::make_shared<StreamPort<asio::ip::tcp::socket>>(weak, std::move(socket));
    // Forget connections that ended, so that a long run with reconnects does not pile them up.
    std::erase_if(self->ports_, [](const std::shared_ptr<Port>& p) { return !p->open(); });
    self->ports_.push_back(port);
    port->start();
    self->accept();
  });
}

void FingerEmulator::answer(const std::uint8_t* bytes, std::size_t n,
                            std::vector<std::uint8_t>& out) {
  if (silent_) {
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (bytes[i] == tt::kRequestHandshake) {
      ++stats_.handshakes;
      out.push_back(tt::kHandshakeReply);
    } else if (bytes[i] == tt::kRequestFrame) {
      const tt::Frame frame = frame_now();
      out.insert(out.end(), frame.begin(), frame.end());
    } else {
      ++stats_.ignored;  // §2.3: any other byte is ignored
    }
  }
}

tt::Frame FingerEmulator::frame_now() {
  const double t = clock_->now();
  const Wrench w = source_->wrench_at(t);
  const Counts counts = model_.counts_for(w, t);
  // The model clamps to 0…4095, so encoding cannot fail.
  const auto frame = tt::encode_frame(counts);
  ++stats_.frames;
  if (on_frame_) {
    on_frame_(stats_.frames, w, counts);
  }
  return frame ? *frame : tt::Frame{};
}

void FingerEmulator::close() {
  closed_ = true;
  error_code ec;
  acceptor_.close(ec);
  for (auto& port : ports_) {
    port->close();
  }
  ports_.clear();
  if (slave_fd_ >= 0) {
    ::close(slave_fd_);
    slave_fd_ = -1;
  }
  if (!options_.pty_link.empty()) {
    ::unlink(options_.pty_link.c_str());
  }
}

const std::string& FingerEmulator::pty_path() const noexcept {
  return options_.pty_link.empty() ? slave_name_ : options_.pty_link;
}

}  // namespace palpa::sim::tactile
