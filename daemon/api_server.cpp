#include "daemon/api_server.hpp"

#include <grp.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <deque>
#include <vector>

#include "palpa/errno_text.hpp"

namespace palpa::daemon {

namespace fs = std::filesystem;
using Stream = asio::local::stream_protocol;
using nlohmann::json;

// The reserved abort slot's connection is for one call: closed if it says nothing for this long.
constexpr std::chrono::seconds kAbortSlotIdle{5};

class ApiConnection final : public RpcPeer, public std::enable_shared_from_this<ApiConnection> {
 public:
  ApiConnection(ApiServer& server, Stream::socket socket, std::uint64_t id, bool abort_slot)
      : server_(&server),
        socket_(std::move(socket)),
        id_(id),
        abort_slot_(abort_slot),
        idle_timer_(server.io_) {
    ucred cred{};
    socklen_t len = sizeof cred;
    if (getsockopt(socket_.native_handle(), SOL_SOCKET, SO_PEERCRED, &cred, &len) == 0) {
      peer_ = {cred.pid, cred.uid, cred.gid};
      role_ = server.role_of(peer_, socket_.native_handle());
    }
  }

  void start() {
    spdlog::info("api: client {} connected: pid {} uid {} gid {}, {}{}", id_, peer_.pid, peer_.uid,
                 peer_.gid, to_string(role_), abort_slot_ ? " (in the slot kept for abort)" : "");
    arm_idle_timer();
    read();
  }

  void waits_for_notifications() override { subscribed_ = true; }

  std::uint64_t id() const override { return id_; }
  PeerCredentials credentials() const override { return peer_; }
  bool connected() const override { return open_; }

  bool notify(std::string_view method, const json& params) override {
    if (!open_) {
      return false;
    }
    send_line(to_line(make_notification(method, params)));
    return open_;
  }

  void send_line(std::string line) {
    if (!open_ || closing_) {
      return;
    }
    // The line end is its own buffer in the gathered write (write()): appending it here would
    // copy an answer of megabytes (an exported trace) into a new allocation on this thread, which
    // answers FRI — measured as missed cycles by tools/bench/socket_load.
    const std::size_t bytes = line.size() + 1;
    // The bound is on what a client leaves unread: one answer of any size (an exported trace of a
    // long run is megabytes) goes out when nothing else is pending.
    if (queued_bytes_ > 0 && queued_bytes_ + bytes > server_->config_.client_write_buffer_bytes) {
      spdlog::warn(
          "api: client {} dropped: it does not read its answers ({} bytes unread, limit {})", id_,
          queued_bytes_ + bytes, server_->config_.client_write_buffer_bytes);
      close();
      return;
    }
    queued_bytes_ += bytes;
    out_.push_back(std::move(line));
    if (!writing_) {
      write();
    }
  }

  // Answers with a last message, then closes once it is written.
  void send_and_close(std::string line) {
    send_line(std::move(line));
    closing_ = true;
    if (open_ && !writing_) {
      close();
    }
  }

  void close() {
    if (!open_) {
      return;
    }
    open_ = false;
    error_code ec;
    socket_.shutdown(Stream::socket::shutdown_both, ec);
    socket_.close(ec);
    for (auto& line : out_) {
      server_->release(std::move(line));
    }
    out_.clear();
    queued_bytes_ = 0;
    server_->bulk_turns_.end(this);
    idle_timer_.cancel();
    ApiServer* server = server_;
    const auto self = shared_from_this();  // stay alive while the server forgets us
    server->remove(id_);
  }

 private:
  void read() {
    socket_.async_read_some(
        asio::buffer(chunk_),
        [self = shared_from_this()](error_code ec, std::size_t n) { self->on_read(ec, n); });
  }

  void on_read(error_code ec, std::size_t n) {
    if (!open_) {
      return;
    }
    if (ec) {
      if (ec != asio::error::eof && ec != asio::error::operation_aborted) {
        spdlog::info("api: client {}: {}", id_, ec.message());
      }
      spdlog::info("api: client {} disconnected", id_);
      close();
      return;
    }
    const std::size_t limit = server_->config_.max_line_bytes;
    std::size_t start = 0;
    const std::string_view data(chunk_.data(), n);
    while (open_ && !closing_) {
      const auto nl = data.find('\n', start);
      if (nl == std::string_view::npos) {
        break;
      }
      const auto piece = data.substr(start, nl - start);
      start = nl + 1;
      if (in_.size() + piece.size() > limit) {
        reject_long_line();
        return;
      }
      in_.append(piece);
      std::string line = std::move(in_);
      in_.clear();
      if (!line.empty() && line.back() == '\r') {
        line.pop_back();
      }
      if (line.find_first_not_of(" \t") == std::string::npos) {
        continue;
      }
      if (server_->cycle_first_) {
        server_->cycle_first_();
      }
      const CallContext ctx{shared_from_this(), role_, abort_slot_};
      std::weak_ptr<ApiConnection> weak = weak_from_this();
      ++pending_;
      server_->methods_.handle_line(
          line, ctx,
          [weak](std::string response) {
            if (auto c = weak.lock()) {
              c->send_line(std::move(response));
            }
          },
          [weak] {
            if (auto c = weak.lock()) {
              c->call_finished();
            }
          });
      if (abort_slot_) {
        // The reserved slot serves one line; what follows it is not read. It closes once that
        // line is answered and the answer written.
        served_ = true;
        close_if_served();
        return;
      }
    }
    arm_idle_timer();
    if (!open_ || closing_) {
      return;
    }
    // The rest is the start of a line; it may not grow beyond the limit.
    const auto rest = data.substr(start);
    if (in_.size() + rest.size() > limit) {
      reject_long_line();
      return;
    }
    in_.append(rest);
    read();
  }

  void call_finished() {
    if (pending_ > 0) {
      --pending_;
    }
    close_if_served();
  }

  void close_if_served() {
    if (abort_slot_ && served_ && pending_ == 0 && open_ && !writing_) {
      close();
    }
  }

  // The idle clock restarts with every chunk read; when it runs out the client is closed unless a
  // call is pending or it waits for notifications.
  void arm_idle_timer() {
    const std::uint32_t seconds = server_->config_.idle_timeout_s;
    if (!abort_slot_ && seconds == 0) {
      return;
    }
    const auto timeout =
        abort_slot_ ? std::chrono::seconds(kAbortSlotIdle) : std::chrono::seconds(seconds);
    idle_timer_.expires_after(timeout);
    idle_timer_.async_wait([weak = weak_from_this()](error_code ec) {
      auto c = weak.lock();
      if (ec || !c || !c->open_) {
        return;
      }
      if (c->pending_ > 0 || c->subscribed_) {
        c->arm_idle_timer();
        return;
      }
      spdlog::info("api: client {} closed: idle for {} s ({})", c->id_,
                   c->abort_slot_ ? kAbortSlotIdle.count()
                                  : static_cast<long>(c->server_->config_.idle_timeout_s),
                   c->abort_slot_ ? "the slot kept for abort" : "api.idle_timeout_s");
      c->close();
    });
  }

  void reject_long_line() {
    spdlog::warn("api: client {} sent a request line over {} bytes; closing", id_,
                 server_->config_.max_line_bytes);
    in_.clear();
    in_.shrink_to_fit();
    send_and_close(to_line(make_error_response(
        nullptr, {kInvalidRequest,
                  "invalid request: line longer than " +
                      std::to_string(server_->config_.max_line_bytes) + " bytes",
                  nullptr})));
  }

  // Called with something queued and no write going on. An answer of megabytes waits for its
  // turn (bulk_turns.hpp); writing_ is set meanwhile, as the output is on its way.
  void write() {
    writing_ = true;
    if (queued_bytes_ > kBulkBytes && !server_->bulk_turns_.take(shared_from_this())) {
      return;  // BulkTurns::end calls start_write() when the turn comes
    }
    start_write();
  }

 public:  // for BulkTurns
  // The write itself: everything queued goes out in one gathered write, a turn at a time.
  void start_write() {
    buffers_.clear();
    static constexpr char kLineEnd = '\n';
    for (const auto& s : out_) {
      buffers_.emplace_back(asio::buffer(s));
      buffers_.emplace_back(asio::buffer(&kLineEnd, 1));
    }
    in_flight_ = out_.size();
    written_ = 0;
    write_turn();
  }

 private:
  // One turn: what the socket takes now (at most its send buffer, kBulkSendBuffer), after the
  // FRI datagrams waiting meanwhile have been served. Each turn is its own handler, so that the
  // cycle is served between two (not asio::async_write, which runs them back to back).
  void write_turn() {
    if (server_->cycle_first_) {
      server_->cycle_first_();
    }
    socket_.async_write_some(buffers_, [self = shared_from_this()](error_code ec, std::size_t n) {
      self->on_write_turn(ec, n);
    });
  }

  void on_write_turn(error_code ec, std::size_t n) {
    if (open_ && !ec) {
      written_ += n;
      // Drop what went; the first buffer left starts where the turn stopped.
      std::size_t gone = 0;
      while (gone < buffers_.size() && n >= buffers_[gone].size()) {
        n -= buffers_[gone].size();
        ++gone;
      }
      buffers_.erase(buffers_.begin(), buffers_.begin() + static_cast<std::ptrdiff_t>(gone));
      if (!buffers_.empty()) {
        buffers_.front() += n;
        write_turn();
        return;
      }
    }
    on_write(ec, written_);
  }

  void on_write(error_code ec, std::size_t n) {
    writing_ = false;
    if (!open_) {
      return;  // close() ended its turn
    }
    if (ec) {
      spdlog::info("api: client {}: write failed: {}", id_, ec.message());
      close();
      return;
    }
    for (std::size_t i = 0; i < in_flight_; ++i) {
      server_->release(std::move(out_.front()));
      out_.pop_front();
    }
    queued_bytes_ -= n;
    server_->bulk_turns_.end(this);  // a later bulk answer of this client queues behind the others'
    if (!out_.empty()) {
      write();
    } else if (closing_) {
      close();
    } else {
      close_if_served();
    }
  }

  ApiServer* server_;
  Stream::socket socket_;
  std::uint64_t id_;
  bool abort_slot_;
  asio::steady_timer idle_timer_;
  Role role_ = Role::kObserver;  // no credentials: the least
  std::size_t pending_ = 0;      // lines whose calls have not all been handled
  bool subscribed_ = false;
  bool served_ = false;  // the abort slot's one line has been read
  PeerCredentials peer_;
  std::array<char, 8192> chunk_{};
  std::string in_;
  std::deque<std::string> out_;
  std::vector<asio::const_buffer> buffers_;
  std::size_t in_flight_ = 0;
  std::size_t written_ = 0;  // of the write going on
  std::size_t queued_bytes_ = 0;
  bool writing_ = false;
  bool open_ = true;
  bool closing_ = false;
};

ApiServer::ApiServer(asio::io_context& io, ApiConfig config, const MethodRegistry& methods)
    : io_(io), config_(std::move(config)), methods_(methods), acceptor_(io), retry_timer_(io) {}

// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
ApiServer::~ApiServer() {
  stop();
}

void ApiServer::release(std::string&& line) {
  if (line.capacity() <= kBulkBytes) {
    return;  // the caller's string frees it: a small block, from this thread's cache
  }
  releaser_.post([done = std::move(line)] {});
}

void ApiServer::on_disconnect(std::function<void(std::uint64_t)> callback) {
  disconnect_callbacks_.push_back(std::move(callback));
}

namespace {

Result<gid_t> group_id(const std::string& name, const std::string& key) {
  std::vector<char> buf(16384);
  group grp{};
  group* found = nullptr;
  const int rc = getgrnam_r(name.c_str(), &grp, buf.data(), buf.size(), &found);
  if (found == nullptr) {
    return fail(key + ": no such group \"" + name + "\"" +
                (rc != 0 ? std::string(": ") + palpa::errno_text(rc) : ""));
  }
  return grp.gr_gid;
}

// Whether the peer has `wanted` as its primary group (SO_PEERCRED) or among its supplementary
// groups as the kernel recorded them when it connected (SO_PEERGROUPS, Linux 4.13). No user
// database lookup: on the io thread, which answers FRI, an NSS lookup may wait on LDAP. These are
// the groups the process really had (a user added to the group logs in again, as for the socket's
// own file mode). Unreadable: not a member (an observer).
bool in_group(int fd, gid_t primary, gid_t wanted) {
  if (primary == wanted) {
    return true;
  }
  std::vector<gid_t> groups(64);
  for (int attempt = 0; attempt < 2; ++attempt) {
    auto len = static_cast<socklen_t>(groups.size() * sizeof(gid_t));
    if (getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups.data(), &len) == 0) {
      groups.resize(len / sizeof(gid_t));
      return std::find(groups.begin(), groups.end(), wanted) != groups.end();
    }
    if (errno != ERANGE) {
      return false;
    }
    groups.resize(len / sizeof(gid_t) + 1);  // len says how many there are
  }
  return false;
}

}  // namespace

Role ApiServer::role_of(const PeerCredentials& peer, int fd) const {
  if (peer.uid == 0 || peer.uid == ::geteuid()) {
    return Role::kOperator;
  }
  if (operator_gid_ && peer.uid != static_cast<uid_t>(-1) &&
      in_group(fd, peer.gid, *operator_gid_)) {
    return Role::kOperator;
  }
  return Role::kObserver;
}

Status ApiServer::listen() {
  if (!config_.operator_group.empty()) {
    auto gid = group_id(config_.operator_group, "api.operator_group");
    if (!gid) {
      return fail(gid.error());
    }
    operator_gid_ = *gid;
  }
  const int n = sd_listen_fds(1);
  if (n < 0) {
    return fail(std::string("socket activation: ") + palpa::errno_text(-n));
  }
  for (int fd = SD_LISTEN_FDS_START; fd < SD_LISTEN_FDS_START + n; ++fd) {
    if (sd_is_socket_unix(fd, SOCK_STREAM, 1, nullptr, 0) > 0) {
      error_code ec;
      acceptor_.assign(Stream(), fd, ec);
      if (ec) {
        return fail("socket activation: cannot use fd " + std::to_string(fd) + ": " + ec.message());
      }
      sockaddr_un addr{};
      socklen_t len = sizeof addr;
      if (getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0 &&
          addr.sun_path[0] != '\0') {
        path_ = addr.sun_path;
      }
      activated_ = true;
      spdlog::info("api: listening on {} (socket from systemd; mode and group from palpad.socket)",
                   path_.string());
      accept();
      return {};
    }
  }
  if (n > 0) {
    spdlog::warn(
        "api: systemd passed {} socket(s), none a listening Unix stream socket; binding {}", n,
        config_.socket.string());
  }
  if (auto s = bind_path(); !s) {
    return s;
  }
  accept();
  return {};
}

Status ApiServer::bind_path() {
  path_ = config_.socket;
  const std::string where = "api.socket " + path_.string();
  std::error_code fec;
  if (path_.has_parent_path() && !fs::exists(path_.parent_path(), fec)) {
    fs::create_directories(path_.parent_path(), fec);
    if (fec) {
      return fail(where + ": cannot create its folder: " + fec.message());
    }
  }
  struct stat st {};
  if (lstat(path_.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      return fail(where + ": exists and is not a socket");
    }
    // A socket file nobody listens on is what a crashed palpad leaves; a live one is another
    // daemon.
    Stream::socket probe(io_);
    error_code ec;
    probe.connect(Stream::endpoint(path_.string()), ec);
    if (!ec) {
      return fail(where + ": another process is listening on it");
    }
    spdlog::info("api: removing stale socket {}", path_.string());
    ::unlink(path_.c_str());
  }
  error_code ec;
  acceptor_.open(Stream(), ec);
  if (!ec) {
    // Bind with no permissions at all, then open up to the configured mode: no moment in which the
    // socket is more open than configured.
    const mode_t old = ::umask(0777);
    acceptor_.bind(Stream::endpoint(path_.string()), ec);
    ::umask(old);
  }
  if (ec) {
    return fail(where + ": cannot bind: " + ec.message());
  }
  owns_file_ = true;
  if (lstat(path_.c_str(), &st) == 0) {
    file_inode_ = st.st_ino;
  }
  if (!config_.group.empty()) {
    auto gid = group_id(config_.group, "api.group");
    if (!gid) {
      return fail(gid.error());
    }
    if (::chown(path_.c_str(), static_cast<uid_t>(-1), *gid) != 0) {
      return fail("api.group: cannot give " + path_.string() + " to group " + config_.group + ": " +
                  palpa::errno_text(errno));
    }
  }
  if (::chmod(path_.c_str(), static_cast<mode_t>(config_.mode)) != 0) {
    return fail("api.mode: cannot set the mode of " + path_.string() + ": " +
                palpa::errno_text(errno));
  }
  acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    return fail(where + ": cannot listen: " + ec.message());
  }
  char mode[8];
  std::snprintf(mode, sizeof mode, "0%03o", config_.mode);
  spdlog::info("api: listening on {} (mode {}{}{})", path_.string(), mode,
               config_.group.empty() ? "" : ", group ", config_.group);
  return {};
}

void ApiServer::accept() {
  acceptor_.async_accept([this](error_code ec, Stream::socket socket) {
    if (stopped_ || ec == asio::error::operation_aborted) {
      return;
    }
    if (ec) {
      // Out of descriptors (EMFILE) and the like: wait instead of spinning on the same error.
      spdlog::error("api: accept failed: {}; retrying in 100 ms", ec.message());
      retry_timer_.expires_after(std::chrono::milliseconds(100));
      retry_timer_.async_wait([this](error_code tec) {
        if (!tec && !stopped_) {
          accept();
        }
      });
      return;
    }
    const std::size_t ordinary = connections_.size() - (abort_slot_ ? 1 : 0);
    const bool into_abort_slot = ordinary >= config_.max_clients && !abort_slot_;
    if (ordinary >= config_.max_clients && abort_slot_) {
      spdlog::warn(
          "api: refusing a client: {} clients connected (api.max_clients) and the slot "
          "kept for abort is taken",
          connections_.size());
      const std::string line =
          to_line(make_error_response(nullptr, {kServerBusy,
                                                "too many clients (api.max_clients is " +
                                                    std::to_string(config_.max_clients) + ")",
                                                nullptr})) +
          "\n";
      // A best-effort answer on a fresh socket: it fits the socket buffer, and it must not block.
      error_code wec;
      socket.non_blocking(true, wec);
      socket.write_some(asio::buffer(line), wec);
      socket.close(wec);
    } else {
      // Each turn of the event loop copies at most this socket's buffer of an answer into the
      // kernel (bulk_turns.hpp): kept small, a turn stays short beside the FRI cycle. Not set,
      // the kernel's default (net.core.wmem_default) is taken.
      error_code bec;
      socket.set_option(asio::socket_base::send_buffer_size(kBulkSendBuffer), bec);
      const std::uint64_t id = next_id_++;
      auto connection =
          std::make_shared<ApiConnection>(*this, std::move(socket), id, into_abort_slot);
      connections_.emplace(id, connection);
      if (into_abort_slot) {
        abort_slot_ = id;
      }
      connection->start();
    }
    accept();
  });
}

void ApiServer::remove(std::uint64_t id) {
  if (abort_slot_ == id) {
    abort_slot_.reset();
  }
  if (connections_.erase(id) != 0) {
    for (const auto& cb : disconnect_callbacks_) {
      cb(id);
    }
  }
}

void ApiServer::stop() {
  if (stopped_) {
    return;
  }
  stopped_ = true;
  bulk_turns_.clear();
  error_code ec;
  retry_timer_.cancel();
  acceptor_.close(ec);
  // close() removes each connection from the map, so walk a copy.
  auto connections = connections_;
  for (auto& [id, c] : connections) {
    c->close();
  }
  if (owns_file_) {
    struct stat st {};
    // Only our own file: a newer palpad may already have replaced it.
    if (lstat(path_.c_str(), &st) == 0 && st.st_ino == file_inode_) {
      ::unlink(path_.c_str());
    }
    owns_file_ = false;
  }
  if (!connections.empty()) {
    spdlog::info("api: closed {} client connection(s)", connections.size());
  }
}

}  // namespace palpa::daemon
