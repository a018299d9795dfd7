#include "tools/palpactl/rpc_client.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "palpa/errno_text.hpp"
#include "tools/palpactl/json_field.hpp"

namespace palpactl {

using nlohmann::json;
using palpa::fail;

namespace {
// A palpad answer longer than this is not one palpactl can use (the largest, an exported trace,
// is about 0.7 kB per sample: 64 MiB holds some 90 000 samples, a quarter of an hour at 100 Hz).
constexpr std::size_t kMaxAnswerBytes = 64u << 20;
}  // namespace

int exit_code_for(const RpcFailure& failure) {
  return failure.kind == RpcFailure::Kind::kUnreachable ||
                 failure.kind == RpcFailure::Kind::kTimeout
             ? 3
             : 1;
}

palpa::Result<RpcClient, RpcFailure> RpcClient::connect(const std::string& socket_path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (socket_path.empty() || socket_path.size() >= sizeof addr.sun_path) {
    return fail(RpcFailure{RpcFailure::Kind::kUnreachable,
                           "cannot reach palpad at " + socket_path + ": not a valid socket path", 0,
                           nullptr});
  }
  std::memcpy(addr.sun_path, socket_path.data(), socket_path.size());
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return fail(RpcFailure{RpcFailure::Kind::kUnreachable,
                           std::string("cannot create a socket: ") + palpa::errno_text(errno), 0,
                           nullptr});
  }
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int e = errno;
    ::close(fd);
    return fail(RpcFailure{RpcFailure::Kind::kUnreachable,
                           "cannot reach palpad at " + socket_path + ": " + palpa::errno_text(e), 0,
                           nullptr});
  }
  return RpcClient(fd, socket_path);
}

RpcClient::RpcClient(RpcClient&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      path_(std::move(other.path_)),
      in_(std::move(other.in_)),
      next_id_(other.next_id_),
      queued_(std::move(other.queued_)),
      handler_(std::move(other.handler_)) {}

RpcClient& RpcClient::operator=(RpcClient&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) {
      ::close(fd_);
    }
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
    in_ = std::move(other.in_);
    next_id_ = other.next_id_;
    queued_ = std::move(other.queued_);
    handler_ = std::move(other.handler_);
  }
  return *this;
}

RpcClient::~RpcClient() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

RpcFailure RpcClient::lost(const std::string& what) const {
  return RpcFailure{RpcFailure::Kind::kUnreachable, "lost palpad at " + path_ + ": " + what, 0,
                    nullptr};
}

palpa::Result<json, RpcFailure> RpcClient::read_message(Clock::time_point deadline) {
  for (;;) {
    if (const auto nl = in_.find('\n'); nl != std::string::npos) {
      const std::string line = in_.substr(0, nl);
      in_.erase(0, nl + 1);
      json message = json::parse(line, nullptr, false);
      if (message.is_discarded()) {
        return fail(RpcFailure{RpcFailure::Kind::kProtocol,
                               "palpad at " + path_ + " sent a line that is not JSON", 0, nullptr});
      }
      return message;
    }
    if (in_.size() > kMaxAnswerBytes) {
      return fail(RpcFailure{RpcFailure::Kind::kProtocol,
                             "palpad at " + path_ + " sent an over-long line", 0, nullptr});
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) {
      return fail(RpcFailure{RpcFailure::Kind::kTimeout,
                             "no answer from palpad at " + path_ + " in time", 0, nullptr});
    }
    pollfd p{fd_, POLLIN, 0};
    const int rc = ::poll(&p, 1, static_cast<int>(left));
    if (rc < 0) {
      if (errno == EINTR) {
        continue;
      }
      return fail(lost(palpa::errno_text(errno)));
    }
    if (rc == 0) {
      continue;
    }
    char buf[65536];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) {
        continue;
      }
      return fail(lost(palpa::errno_text(errno)));
    }
    if (n == 0) {
      return fail(lost("it closed the connection"));
    }
    in_.append(buf, static_cast<std::size_t>(n));
  }
}

palpa::Result<json, RpcFailure> RpcClient::call(const std::string& method, const json& params,
                                                std::chrono::milliseconds timeout) {
  const std::int64_t id = next_id_++;
  json request = {{"jsonrpc", "2.0"}, {"id", id}, {"method", method}};
  if (!params.is_null()) {
    request["params"] = params;
  }
  std::string line = request.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  std::size_t sent = 0;
  while (sent < line.size()) {
    const ssize_t n = ::send(fd_, line.data() + sent, line.size() - sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      return fail(lost(palpa::errno_text(errno)));
    }
    sent += static_cast<std::size_t>(n);
  }
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    auto message = read_message(deadline);
    if (!message) {
      return fail(std::move(message).error());
    }
    json& m = *message;
    if (!m.is_object()) {
      return fail(RpcFailure{RpcFailure::Kind::kProtocol,
                             "palpad sent a message that is not an object", 0, nullptr});
    }
    if (!m.contains("id")) {
      if (m.contains("method") && m["method"].is_string()) {
        Notification n{m["method"].get<std::string>(), m.value("params", json(nullptr))};
        if (handler_) {
          handler_(n);
        } else {
          queued_.push_back(std::move(n));
        }
      }
      continue;
    }
    if (m["id"] != json(id)) {
      // An error without a usable id (a parse error, "too many clients") still ends this call.
      if (m["id"].is_null() && m.contains("error")) {
        const json& e = m["error"];
        return fail(RpcFailure{RpcFailure::Kind::kRpc, string_or(e, "message", "error"),
                               static_cast<int>(integer_or(e, "code", 0)),
                               e.value("data", json(nullptr))});
      }
      continue;
    }
    if (m.contains("error")) {
      const json& e = m["error"];
      if (!e.is_object()) {
        return fail(
            RpcFailure{RpcFailure::Kind::kProtocol, "palpad sent a malformed error", 0, nullptr});
      }
      return fail(RpcFailure{RpcFailure::Kind::kRpc, string_or(e, "message", "error"),
                             static_cast<int>(integer_or(e, "code", 0)),
                             e.value("data", json(nullptr))});
    }
    if (!m.contains("result")) {
      return fail(RpcFailure{RpcFailure::Kind::kProtocol,
                             "palpad's response has neither result nor error", 0, nullptr});
    }
    return std::move(m["result"]);
  }
}

palpa::Result<Notification, RpcFailure> RpcClient::next_notification(
    std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    if (!queued_.empty()) {
      Notification n = std::move(queued_.front());
      queued_.pop_front();
      return n;
    }
    auto message = read_message(deadline);
    if (!message) {
      return fail(std::move(message).error());
    }
    const json& m = *message;
    if (m.is_object() && !m.contains("id") && m.contains("method") && m["method"].is_string()) {
      queued_.push_back({m["method"].get<std::string>(), m.value("params", json(nullptr))});
    }
  }
}

}  // namespace palpactl
