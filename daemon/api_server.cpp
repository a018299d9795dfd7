#include "daemon/api_server.hpp"

#include <grp.h>
#include <pthread.h>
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
#include "palpa/leave_realtime.hpp"

namespace palpa::daemon {

namespace fs = std::filesystem;
using Stream = asio::local::stream_protocol;
using nlohmann::json;

// The reserved abort slot's connection is for one call: closed if it says nothing for this long.
constexpr std::chrono::seconds kAbortSlotIdle{5};

// A connection as the methods see it, on the io thread: what a handler may keep (`subscribe`) and
// call. It refers to its connection weakly and reaches it only through the socket thread's inbox,
// so the io thread never touches a socket, a timer or an output queue; the flags both threads
// read are atomics.
class ApiPeer final : public RpcPeer {
 public:
  ApiPeer(ApiServer& server, std::uint64_t id, PeerCredentials credentials, Role role,
          bool abort_slot)
      : server_(&server),
        id_(id),
        credentials_(credentials),
        role_(role),
        abort_slot_(abort_slot) {}

  // The socket thread, before the first request line is handed on.
  void attach(std::weak_ptr<ApiConnection> connection) { connection_ = std::move(connection); }

  std::uint64_t id() const override { return id_; }
  PeerCredentials credentials() const override { return credentials_; }
  bool connected() const override { return open_.load(std::memory_order_acquire); }
  Role role() const { return role_; }
  bool abort_slot() const { return abort_slot_; }
  bool subscribed() const { return subscribed_.load(std::memory_order_acquire); }

  void waits_for_notifications() override { subscribed_.store(true, std::memory_order_release); }

  // Serialised here, on the io thread, written on the socket thread.
  bool notify(std::string_view method, const json& params) override {
    if (!connected()) {
      return false;
    }
    send(to_line(make_notification(method, params)));
    return connected();
  }

  // The io thread: a response line for the socket thread to write. Nothing once the client went.
  void send(std::string line);
  // The io thread: every call of one request line has been handled.
  void finished();
  // The socket thread: the connection closed.
  void closed() { open_.store(false, std::memory_order_release); }

 private:
  // Asks the socket thread to run `job` on the connection, if it is still there then.
  template <class Job>
  void on_socket_thread(Job job) {
    if (!connected()) {
      return;  // and after stop() every peer is closed: the server is not touched again
    }
    server_->socket_inbox_.post([weak = connection_, job = std::move(job)]() mutable {
      if (auto connection = weak.lock()) {
        job(*connection);
      }
    });
  }

  ApiServer* server_;
  const std::uint64_t id_;
  const PeerCredentials credentials_;
  const Role role_;
  const bool abort_slot_;
  std::weak_ptr<ApiConnection> connection_;
  std::atomic<bool> open_{true};
  std::atomic<bool> subscribed_{false};
};

// One client, on the socket thread: its reads, its output queue, its idle timer.
class ApiConnection final : public std::enable_shared_from_this<ApiConnection> {
 public:
  ApiConnection(ApiServer& server, Stream::socket socket, std::uint64_t id, bool abort_slot)
      : server_(&server),
        socket_(std::move(socket)),
        id_(id),
        abort_slot_(abort_slot),
        idle_timer_(server.socket_io_) {
    ucred cred{};
    socklen_t len = sizeof cred;
    PeerCredentials credentials;
    Role role = Role::kObserver;  // no credentials: the least
    if (getsockopt(socket_.native_handle(), SOL_SOCKET, SO_PEERCRED, &cred, &len) == 0) {
      credentials = {cred.pid, cred.uid, cred.gid};
      role = server.role_of(credentials, socket_.native_handle());
    }
    peer_ = std::make_shared<ApiPeer>(server, id, credentials, role, abort_slot);
  }

  void start() {
    peer_->attach(weak_from_this());
    const PeerCredentials who = peer_->credentials();
    spdlog::info("api: client {} connected: pid {} uid {} gid {}, {}{}", id_, who.pid, who.uid,
                 who.gid, to_string(peer_->role()),
                 abort_slot_ ? " (in the slot kept for abort)" : "");
    arm_idle_timer();
    read();
  }

  void send_line(std::string line) {
    if (!open_ || closing_) {
      return;
    }
    // The line end is its own buffer in the gathered write (write()): appending it here would
    // copy an answer of megabytes (an exported trace) into a new allocation.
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
    peer_->closed();
    error_code ec;
    socket_.shutdown(Stream::socket::shutdown_both, ec);
    socket_.close(ec);
    out_.clear();
    queued_bytes_ = 0;
    idle_timer_.cancel();
    ApiServer* server = server_;
    const auto self = shared_from_this();  // stay alive while the server forgets us
    server->remove(id_);
  }

  void call_finished() {
    if (pending_ > 0) {
      --pending_;
    }
    close_if_served();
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
      // The methods run on the io thread; a client that goes meanwhile still has its line handled
      // (palpactl's Ctrl-C sends `abort` and hangs up).
      ++pending_;
      server_->method_inbox_.post([server = server_, peer = peer_, line = std::move(line)] {
        server->handle_line(peer, line);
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
      if (c->pending_ > 0 || c->peer_->subscribed()) {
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

  // Called with something queued and no write going on: everything queued goes out in one
  // gathered write.
  void write() {
    writing_ = true;
    buffers_.clear();
    static constexpr char kLineEnd = '\n';
    for (const auto& s : out_) {
      buffers_.emplace_back(asio::buffer(s));
      buffers_.emplace_back(asio::buffer(&kLineEnd, 1));
    }
    in_flight_ = out_.size();
    asio::async_write(socket_, buffers_,
                      [self = shared_from_this()](error_code ec, std::size_t written) {
                        self->on_write(ec, written);
                      });
  }

  void on_write(error_code ec, std::size_t n) {
    writing_ = false;
    if (!open_) {
      return;
    }
    if (ec) {
      spdlog::info("api: client {}: write failed: {}", id_, ec.message());
      close();
      return;
    }
    out_.erase(out_.begin(), out_.begin() + static_cast<std::ptrdiff_t>(in_flight_));
    queued_bytes_ -= n;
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
  std::shared_ptr<ApiPeer> peer_;  // its credentials and role, as the methods see them
  std::size_t pending_ = 0;        // lines whose calls have not all been handled
  bool served_ = false;            // the abort slot's one line has been read
  std::array<char, 8192> chunk_{};
  std::string in_;
  std::deque<std::string> out_;
  std::vector<asio::const_buffer> buffers_;
  std::size_t in_flight_ = 0;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false;
  bool open_ = true;
  bool closing_ = false;
};

void ApiPeer::send(std::string line) {
  on_socket_thread(
      [line = std::move(line)](ApiConnection& c) mutable { c.send_line(std::move(line)); });
}

void ApiPeer::finished() {
  on_socket_thread([](ApiConnection& c) { c.call_finished(); });
}

ApiServer::ApiServer(asio::io_context& io, ApiConfig config, const MethodRegistry& methods)
    : io_(io),
      config_(std::move(config)),
      methods_(methods),
      acceptor_(socket_io_),
      retry_timer_(socket_io_) {}

// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
ApiServer::~ApiServer() {
  stop();
}

void ApiServer::on_disconnect(std::function<void(std::uint64_t)> callback) {
  disconnect_callbacks_.push_back(std::move(callback));
}

void ApiServer::handle_line(const std::shared_ptr<ApiPeer>& peer, const std::string& line) const {
  if (stopped_.load(std::memory_order_acquire)) {
    return;
  }
  const CallContext ctx{peer, peer->role(), peer->abort_slot()};
  // Weak: an answer that comes after the client went (an export still on the worker) does not
  // keep its peer.
  const std::weak_ptr<ApiPeer> weak = peer;
  methods_.handle_line(
      line, ctx,
      [weak](std::string response) {
        if (auto p = weak.lock()) {
          p->send(std::move(response));
        }
      },
      [weak] {
        if (auto p = weak.lock()) {
          p->finished();
        }
      });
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
      start_thread();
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
  start_thread();
  return {};
}

void ApiServer::start_thread() {
  accept();
  thread_ = std::thread([this] {
    // Created by the io thread, it would inherit SCHED_FIFO: the copies into the clients' sockets
    // would then hold a core as long as the cycle does (leave_realtime.hpp).
    leave_realtime();
    pthread_setname_np(pthread_self(), "palpad-socket");
    socket_io_.run();
  });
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
    Stream::socket probe(socket_io_);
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
      const std::uint64_t id = next_id_++;
      auto connection =
          std::make_shared<ApiConnection>(*this, std::move(socket), id, into_abort_slot);
      connections_.emplace(id, connection);
      clients_.store(connections_.size(), std::memory_order_relaxed);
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
    clients_.store(connections_.size(), std::memory_order_relaxed);
    method_inbox_.post([this, id] {
      for (const auto& cb : disconnect_callbacks_) {
        cb(id);
      }
    });
  }
}

void ApiServer::close_all() {
  error_code ec;
  retry_timer_.cancel();
  acceptor_.close(ec);
  // close() removes each connection from the map, so walk a copy.
  auto connections = connections_;
  for (auto& [id, c] : connections) {
    c->close();
  }
  if (!connections.empty()) {
    spdlog::info("api: closed {} client connection(s)", connections.size());
  }
  socket_inbox_.close();  // the last wait: socket_io_.run() returns once the cancelled ones ran
}

void ApiServer::stop() {
  if (stopped_.exchange(true, std::memory_order_acq_rel)) {
    return;
  }
  if (thread_.joinable()) {
    socket_inbox_.post([this] { close_all(); });
    thread_.join();
  } else {
    close_all();  // never listened: no thread runs beside
  }
  method_inbox_.close();  // the disconnects queued above still run
  if (owns_file_) {
    struct stat st {};
    // Only our own file: a newer palpad may already have replaced it.
    if (lstat(path_.c_str(), &st) == 0 && st.st_ino == file_inode_) {
      ::unlink(path_.c_str());
    }
    owns_file_ = false;
  }
}

}  // namespace palpa::daemon
