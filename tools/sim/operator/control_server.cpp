#include "tools/sim/operator/control_server.hpp"

#include <sys/stat.h>

#include <array>
#include <utility>

#include "palpa/errno_text.hpp"

namespace palpa::sim {

namespace fs = std::filesystem;
using Stream = asio::local::stream_protocol;

namespace {
constexpr std::size_t kMaxSocketPath = 107;  // sun_path minus the terminating NUL
}  // namespace

class ControlConnection : public std::enable_shared_from_this<ControlConnection> {
 public:
  ControlConnection(ControlServer* server, Stream::socket socket, std::uint64_t id)
      : server_(server), socket_(std::move(socket)), id_(id), idle_(socket_.get_executor()) {}

  void start() {
    arm_idle();
    read();
  }

  // Says `line` and closes (a client over the limit).
  void refuse(std::string line) { write(std::move(line), true); }

  void close() {
    if (!open_) {
      return;
    }
    open_ = false;
    error_code ec;
    socket_.shutdown(Stream::socket::shutdown_both, ec);
    socket_.close(ec);
    idle_.cancel();
    const auto self = shared_from_this();  // stay alive while the server forgets us
    server_->remove(id_);
  }

 private:
  void read() {
    socket_.async_read_some(asio::buffer(chunk_),
                            [self = shared_from_this()](error_code ec, std::size_t n) {
                              if (!self->open_) {
                                return;
                              }
                              if (ec) {
                                self->close();
                                return;
                              }
                              self->in_.append(self->chunk_.data(), n);
                              self->arm_idle();
                              self->serve();
                            });
  }

  // Answers the first whole line in the buffer (the rest waits for its answer to be written), or
  // reads on.
  void serve() {
    const auto nl = in_.find('\n');
    if (nl == std::string::npos) {
      if (in_.size() > server_->max_line_ + 1) {  // + 1: a "\r" before the newline still to come
        overlong();
        return;
      }
      read();
      return;
    }
    if (nl > server_->max_line_ + 1) {
      overlong();
      return;
    }
    const std::string line = in_.substr(0, nl);
    in_.erase(0, nl + 1);
    write(server_->handle_(line), false);
  }

  void overlong() {
    in_.clear();
    in_.shrink_to_fit();
    write(server_->overlong_, true);
  }

  void write(std::string line, bool then_close) {
    out_ = std::move(line);
    out_ += '\n';
    asio::async_write(socket_, asio::buffer(out_),
                      [self = shared_from_this(), then_close](error_code ec, std::size_t) {
                        if (!self->open_) {
                          return;
                        }
                        if (ec || then_close) {
                          self->close();
                          return;
                        }
                        self->serve();
                      });
  }

  void arm_idle() {
    idle_.expires_after(ControlServer::kIdleTimeout);
    idle_.async_wait([weak = weak_from_this()](error_code ec) {
      if (auto c = weak.lock(); !ec && c) {
        c->close();
      }
    });
  }

  ControlServer* server_;
  Stream::socket socket_;
  std::uint64_t id_;
  asio::steady_timer idle_;
  bool open_ = true;
  std::array<char, 512> chunk_{};
  std::string in_;
  std::string out_;
};

ControlServer::ControlServer(asio::io_context& io, Handler handle, std::size_t max_line,
                             std::string overlong)
    : io_(io),
      handle_(std::move(handle)),
      max_line_(max_line),
      overlong_(std::move(overlong)),
      acceptor_(io),
      retry_(io) {}

// stop() can throw only std::bad_alloc (copying the connection map) or what Asio throws when the
// OS refuses an operation on a descriptor this server owns; then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
ControlServer::~ControlServer() {
  stop();
}

Status ControlServer::listen(const fs::path& path) {
  const std::string where = "control socket " + path.string();
  if (path.string().size() > kMaxSocketPath) {
    return fail(where + ": longer than " + std::to_string(kMaxSocketPath) + " bytes");
  }
  std::error_code fs_ec;
  const fs::file_status st = fs::symlink_status(path, fs_ec);
  if (fs::exists(st)) {
    if (!fs::is_socket(st)) {
      return fail(where + ": exists and is not a socket");
    }
    // A socket nobody accepts on is what a killed palpa-sim left: replaced.
    Stream::socket probe(io_);
    error_code ec;
    probe.connect(Stream::endpoint(path.string()), ec);
    if (!ec) {
      return fail(where + ": another program listens on it");
    }
    fs::remove(path, fs_ec);
  }
  error_code ec;
  acceptor_.open(Stream(), ec);
  if (!ec) {
    acceptor_.bind(Stream::endpoint(path.string()), ec);
  }
  if (!ec) {
    acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  }
  if (ec) {
    error_code ignored;
    acceptor_.close(ignored);
    return fail(where + ": " + ec.message());
  }
  path_ = path;
  listening_ = true;
  if (::chmod(path.c_str(), 0660) != 0) {
    const std::string reason = errno_text(errno);
    stop();
    return fail(where + ": chmod 0660: " + reason);
  }
  accept();
  return {};
}

void ControlServer::accept() {
  acceptor_.async_accept([this](error_code ec, Stream::socket socket) {
    if (!listening_) {
      return;
    }
    if (ec) {
      // Out of descriptors (or the like): try again in a moment rather than spin.
      retry_.expires_after(std::chrono::milliseconds(100));
      retry_.async_wait([this](error_code timer_ec) {
        if (!timer_ec && listening_) {
          accept();
        }
      });
      return;
    }
    {
      auto c = std::make_shared<ControlConnection>(this, std::move(socket), next_id_++);
      const bool full = connections_.size() >= kMaxClients;
      connections_.emplace(next_id_ - 1, c);
      if (full) {
        c->refuse(R"({"ok": false, "error": "too many operator connections (at most )" +
                  std::to_string(kMaxClients) + R"(): try again later"})");
      } else {
        c->start();
      }
    }
    accept();
  });
}

void ControlServer::remove(std::uint64_t id) {
  connections_.erase(id);
}

void ControlServer::stop() {
  if (listening_) {
    listening_ = false;
    error_code ec;
    acceptor_.close(ec);
    retry_.cancel();
    std::error_code fs_ec;
    fs::remove(path_, fs_ec);
  }
  auto connections = connections_;  // close() removes each from connections_
  for (auto& [id, c] : connections) {
    c->close();
  }
}

}  // namespace palpa::sim
