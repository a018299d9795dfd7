// The socket API: a Unix stream socket carrying JSON-RPC 2.0, one JSON object per line. The
// listening socket comes from systemd (socket activation) or is bound at the configured path. Every
// client is bounded: a request line longer than api.max_line_bytes is answered with an error and
// the connection closed; a client whose unread output exceeds api.client_write_buffer_bytes is
// dropped. A client silent for api.idle_timeout_s (no call pending, not subscribed) is closed.
// Roles (docs/interfaces.md "Roles"): each connection's role is decided once, at accept, from
// SO_PEERCRED: root, palpad's own user and members of api.operator_group are operators, everyone
// else an observer; the registry checks it per method. One connection is admitted above
// api.max_clients, into the slot kept for `abort`: it may call abort, status and version once.
//
// Two threads (docs/architecture.md "Threads"). The socket — accepting, reading request lines,
// writing answers, the clients' timers — runs on the server's own **socket thread**, at normal
// priority and with its own io_context. The methods run on the io thread whose io_context the
// server was given (palpad's, which answers FRI): each request line is handed there, and each
// answer and notification handed back, through an IoInbox each way (io_inbox.hpp: no lock the two
// threads share). So fifty clients' reads and their megabytes of exports are copied into the kernel
// beside the FRI cycle, on the other core or preempted by it, never in front of it (issue 16
// item 5, tools/bench/socket_load).
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "config/config.hpp"
#include "daemon/json_rpc.hpp"
#include "palpa/asio.hpp"
#include "palpa/io_inbox.hpp"
#include "palpa/result.hpp"

namespace palpa::daemon {

class ApiConnection;
class ApiPeer;

class ApiServer {
 public:
  // `io`: where the methods run (and on_disconnect's callbacks). Its thread calls stop().
  ApiServer(asio::io_context& io, ApiConfig config, const MethodRegistry& methods);
  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  ~ApiServer();
  ApiServer(const ApiServer&) = delete;
  ApiServer& operator=(const ApiServer&) = delete;

  // Takes the socket systemd passed (sd_listen_fds), else binds config.socket (mode and group from
  // the configuration; a stale socket file is replaced, a live one is an error), then starts the
  // socket thread, which accepts. Called once, before `io` runs the methods.
  Status listen();

  // On the io thread: closes the listener and every connection on the socket thread, joins it, and
  // removes the socket file if this server created it. Request lines read before are not handled.
  void stop();

  const std::filesystem::path& path() const { return path_; }
  bool socket_activated() const { return activated_; }
  // Any thread: the connections open now.
  std::size_t client_count() const { return clients_.load(std::memory_order_relaxed); }

  // The role of a peer: operator when its uid is 0 or palpad's euid, or its gid or one of its
  // supplementary groups (the kernel's, SO_PEERGROUPS on the connection `fd`) is
  // api.operator_group.
  Role role_of(const PeerCredentials& peer, int fd) const;  // fd: the connection (SO_PEERGROUPS)

  // Called on the io thread with the connection id when a client goes (closed, dropped or at
  // stop()). Register before listen().
  void on_disconnect(std::function<void(std::uint64_t)> callback);

 private:
  friend class ApiConnection;
  friend class ApiPeer;
  Status bind_path();
  void start_thread();            // accepts, then the socket thread runs
  void accept();                  // socket thread
  void close_all();               // socket thread
  void remove(std::uint64_t id);  // socket thread
  // On the io thread: one request line of the connection `peer`.
  void handle_line(const std::shared_ptr<ApiPeer>& peer, const std::string& line) const;

  asio::io_context& io_;  // the methods' thread
  ApiConfig config_;
  const MethodRegistry& methods_;
  // The socket thread's own. Declared first: every socket, timer and wait below is destroyed
  // before it.
  asio::io_context socket_io_;
  asio::local::stream_protocol::acceptor acceptor_;
  asio::steady_timer retry_timer_;
  std::filesystem::path path_;
  bool activated_ = false;
  bool owns_file_ = false;
  std::uint64_t file_inode_ = 0;
  std::atomic<bool> stopped_{false};
  std::optional<gid_t> operator_gid_;        // api.operator_group, resolved at listen()
  std::optional<std::uint64_t> abort_slot_;  // the connection in the reserved slot
  std::uint64_t next_id_ = 1;
  std::map<std::uint64_t, std::shared_ptr<ApiConnection>> connections_;  // socket thread
  std::atomic<std::size_t> clients_{0};
  std::vector<std::function<void(std::uint64_t)>> disconnect_callbacks_;  // io thread
  IoInbox socket_inbox_{socket_io_};  // io thread → socket thread: answers, notifications
  // Socket thread → io thread: request lines, disconnects. Its jobs hold ApiPeers, which refer to
  // their connection weakly: a connection, whose socket is the socket thread's, is never destroyed
  // on the io thread.
  IoInbox method_inbox_{io_};
  std::thread thread_;  // the socket thread; joined by stop()
};

}  // namespace palpa::daemon
