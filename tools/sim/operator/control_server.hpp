// palpa-sim's control socket (docs/sim.md, "The operator"): a Unix stream socket, mode 0660, on
// which each request line is handed to `handle` and its answer written back as one line. It runs
// on the io_context that steps the world, so a handler may touch the world directly. Every client
// is bounded: one request at a time (the next line is read once the answer is written), a line over
// kMaxRequestBytes is answered with an error and the connection closed, at most kMaxClients at
// once (one more is told so and closed), and a client silent for kIdleTimeout is closed.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "palpa/asio.hpp"
#include "palpa/result.hpp"

namespace palpa::sim {

class ControlConnection;

class ControlServer {
 public:
  static constexpr std::size_t kMaxClients = 8;
  static constexpr std::chrono::seconds kIdleTimeout{60};

  // handle: a request line (no newline) → its answer (no newline).
  using Handler = std::function<std::string(std::string_view)>;
  // overlong: the answer to a line over `max_line` bytes.
  ControlServer(asio::io_context& io, Handler handle, std::size_t max_line, std::string overlong);
  // Calls stop(): see control_server.cpp for what may escape it.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  // Binds `path` (a stale socket file is replaced; a live socket or another file is an error),
  // sets mode 0660 and accepts.
  Status listen(const std::filesystem::path& path);
  // Closes the listener and every connection and removes the socket file.
  void stop();

  const std::filesystem::path& path() const { return path_; }
  std::size_t client_count() const { return connections_.size(); }

 private:
  friend class ControlConnection;
  void accept();
  void remove(std::uint64_t id);

  asio::io_context& io_;
  Handler handle_;
  std::size_t max_line_;
  std::string overlong_;
  asio::local::stream_protocol::acceptor acceptor_;
  asio::steady_timer retry_;
  std::filesystem::path path_;
  bool listening_ = false;
  std::uint64_t next_id_ = 1;
  std::map<std::uint64_t, std::shared_ptr<ControlConnection>> connections_;
};

}  // namespace palpa::sim
