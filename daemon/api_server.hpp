// The socket API: a Unix stream socket carrying JSON-RPC 2.0, one JSON object per line. The
// listening socket comes from systemd (socket activation) or is bound at the configured path. Every
// client is bounded: a request line longer than api.max_line_bytes is answered with an error and
// the connection closed; a client whose unread output exceeds api.client_write_buffer_bytes is
// dropped. A client silent for api.idle_timeout_s (no call pending, not subscribed) is closed.
// Roles (docs/interfaces.md "Roles"): each connection's role is decided once, at accept, from
// SO_PEERCRED: root, palpad's own user and members of api.operator_group are operators, everyone
// else an observer; the registry checks it per method. One connection is admitted above
// api.max_clients, into the slot kept for `abort`: it may call abort, status and version once.
// Nothing here blocks the event loop.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "config/config.hpp"
#include "daemon/bulk_turns.hpp"
#include "daemon/json_rpc.hpp"
#include "palpa/asio.hpp"
#include "palpa/result.hpp"
#include "palpa/worker_thread.hpp"

namespace palpa::daemon {

class ApiConnection;

class ApiServer {
 public:
  ApiServer(asio::io_context& io, ApiConfig config, const MethodRegistry& methods);
  // Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
  // then ending the process is right.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  ~ApiServer();
  ApiServer(const ApiServer&) = delete;
  ApiServer& operator=(const ApiServer&) = delete;

  // Takes the socket systemd passed (sd_listen_fds), else binds config.socket (mode and group from
  // the configuration; a stale socket file is replaced, a live one is an error), then accepts.
  Status listen();

  // Closes the listener and every connection; removes the socket file if this server created it.
  void stop();

  const std::filesystem::path& path() const { return path_; }
  bool socket_activated() const { return activated_; }
  std::size_t client_count() const { return connections_.size(); }

  // The role of a peer: operator when its uid is 0 or palpad's euid, or its gid or one of its
  // supplementary groups (the kernel's, SO_PEERGROUPS on the connection `fd`) is
  // api.operator_group.
  Role role_of(const PeerCredentials& peer, int fd) const;  // fd: the connection (SO_PEERGROUPS)

  // Called with the connection id when a client goes (closed, dropped or at stop()).
  void on_disconnect(std::function<void(std::uint64_t)> callback);

  // Called before each request line a client sent is handled and before each write turn: palpad
  // serves the FRI datagrams waiting meanwhile (fri::ClientSession::serve_waiting), so that fifty
  // clients' handlers in one turn of the event loop do not hold the cycle off. Empty: nothing.
  void set_cycle_first(std::function<void()> serve) { cycle_first_ = std::move(serve); }

 private:
  friend class ApiConnection;
  Status bind_path();
  void accept();
  void remove(std::uint64_t id);
  // A written (or abandoned) answer of more than kBulkBytes is freed on releaser_, not here.
  void release(std::string&& line);

  asio::io_context& io_;
  ApiConfig config_;
  const MethodRegistry& methods_;
  asio::local::stream_protocol::acceptor acceptor_;
  asio::steady_timer retry_timer_;
  std::filesystem::path path_;
  bool activated_ = false;
  bool owns_file_ = false;
  std::uint64_t file_inode_ = 0;
  bool stopped_ = false;
  std::optional<gid_t> operator_gid_;        // api.operator_group, resolved at listen()
  std::optional<std::uint64_t> abort_slot_;  // the connection in the reserved slot
  std::uint64_t next_id_ = 1;
  std::map<std::uint64_t, std::shared_ptr<ApiConnection>> connections_;
  BulkTurns<ApiConnection> bulk_turns_;  // answers of megabytes, one client at a time
  std::vector<std::function<void(std::uint64_t)>> disconnect_callbacks_;
  std::function<void()> cycle_first_;
  // Frees the answers of megabytes off the io thread, which answers FRI. Such an answer was
  // allocated on the worker that serialised it; freeing it gives its pages back to that thread's
  // allocator — munmap under the process's mmap lock, or the worker's arena under the arena's
  // mutex — and either can wait for the worker, at normal priority, to run again (the priority
  // inversion io_inbox.hpp describes). Declared last: destroyed first, it frees what is queued.
  WorkerThread releaser_;
};

}  // namespace palpa::daemon
