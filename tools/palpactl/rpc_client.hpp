// A small blocking JSON-RPC 2.0 client for palpad's socket (one JSON object per line), used by
// every palpactl command that talks to the daemon. Notifications that arrive (after `subscribe`)
// are handed to a callback while a call waits, or read one at a time with next_notification().
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <deque>
#include <functional>
#include <string>

#include "palpa/result.hpp"

namespace palpactl {

struct RpcFailure {
  enum class Kind {
    kUnreachable,  // no daemon on the socket, or it went away: exit code 3
    kTimeout,      // connected, but no answer in time: exit code 3
    kProtocol,     // the daemon's answer is not JSON-RPC
    kRpc,          // the daemon answered with a JSON-RPC error: exit code 1
  };
  Kind kind = Kind::kUnreachable;
  std::string message;  // says which socket when the daemon cannot be reached
  int code = 0;         // JSON-RPC error code (rpc)
  nlohmann::json data;  // JSON-RPC error data (rpc)
};

struct Notification {
  std::string method;
  nlohmann::json params;
};

// The exit code of interfaces.md for a failure: 3 when the daemon cannot be reached, else 1.
int exit_code_for(const RpcFailure& failure);

class RpcClient {
 public:
  using Clock = std::chrono::steady_clock;

  static palpa::Result<RpcClient, RpcFailure> connect(const std::string& socket_path);

  RpcClient(RpcClient&& other) noexcept;
  RpcClient& operator=(RpcClient&& other) noexcept;
  RpcClient(const RpcClient&) = delete;
  RpcClient& operator=(const RpcClient&) = delete;
  ~RpcClient();

  // Sends a request and waits for its response; notifications arriving meanwhile go to the
  // notification handler if one is set, else are queued for next_notification().
  palpa::Result<nlohmann::json, RpcFailure> call(
      const std::string& method, const nlohmann::json& params = nullptr,
      std::chrono::milliseconds timeout = std::chrono::seconds(10));

  void on_notification(std::function<void(const Notification&)> handler) {
    handler_ = std::move(handler);
  }

  // The next notification, waiting up to `timeout`.
  palpa::Result<Notification, RpcFailure> next_notification(std::chrono::milliseconds timeout);

  const std::string& socket_path() const { return path_; }

 private:
  RpcClient(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  palpa::Result<nlohmann::json, RpcFailure> read_message(Clock::time_point deadline);
  RpcFailure lost(const std::string& what) const;

  int fd_ = -1;
  std::string path_;
  std::string in_;
  std::int64_t next_id_ = 1;
  std::deque<Notification> queued_;
  std::function<void(const Notification&)> handler_;
};

}  // namespace palpactl
