// JSON-RPC 2.0 (https://www.jsonrpc.org/specification) over lines: the method registry and the
// dispatch of one request line. Independent of the socket so it is tested alone; api_server.hpp
// carries the lines. A later component adds a method with register_method() and nothing else.
#pragma once

#include <sys/types.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "palpa/result.hpp"

namespace palpa::daemon {

// Error codes of JSON-RPC 2.0 §5.1, and palpad's own in the server range -32000..-32099.
enum RpcErrorCode : int {
  kParseError = -32700,
  kInvalidRequest = -32600,
  kMethodNotFound = -32601,
  kInvalidParams = -32602,
  kInternalError = -32603,
  kServerBusy = -32000,       // too many clients
  kOperationFailed = -32001,  // the method ran and failed (device fault, limit, ...)
};

struct RpcError {
  int code = kInternalError;
  std::string message;
  nlohmann::json data;  // null: no "data" member
};

RpcError invalid_params(std::string message);
RpcError operation_failed(std::string message, nlohmann::json data = nullptr);

using RpcResult = Result<nlohmann::json, RpcError>;

struct PeerCredentials {
  pid_t pid = -1;
  uid_t uid = static_cast<uid_t>(-1);
  gid_t gid = static_cast<gid_t>(-1);
};

// The connection a call came on. Handlers may keep the shared_ptr (e.g. `subscribe`) and send
// notifications on it later; once the client has gone, connected() is false and notify() does
// nothing.
class RpcPeer {
 public:
  virtual ~RpcPeer() = default;
  virtual std::uint64_t id() const = 0;
  virtual PeerCredentials credentials() const = 0;
  virtual bool connected() const = 0;
  // Sends {"jsonrpc":"2.0","method":method,"params":params}; false when the client has gone or was
  // dropped for not reading.
  virtual bool notify(std::string_view method, const nlohmann::json& params) = 0;
};

struct CallContext {
  std::shared_ptr<RpcPeer> peer;  // null in calls that do not come from a connection
};

// Answers a call that finishes later. Call it once; later calls, and calls after the client has
// gone, do nothing.
class Responder {
 public:
  explicit Responder(std::function<void(RpcResult)> send)
      : send_(std::make_shared<std::function<void(RpcResult)>>(std::move(send))) {}
  void operator()(RpcResult result) const;

 private:
  std::shared_ptr<std::function<void(RpcResult)>> send_;
};

// params is the request's "params": an object, an array, or null when absent.
using MethodHandler =
    std::function<RpcResult(const nlohmann::json& params, const CallContext& ctx)>;
using AsyncMethodHandler =
    std::function<void(const nlohmann::json& params, const CallContext& ctx, Responder respond)>;

// Absent (null), {} or []: what a method without parameters accepts.
bool no_params(const nlohmann::json& params);
// For handlers that take no parameters: null, {} and [] pass, anything else is kInvalidParams.
Result<void, RpcError> expect_no_params(std::string_view method, const nlohmann::json& params);

class MethodRegistry {
 public:
  // Registering a name twice is a programming error: std::logic_error (at start-up only).
  void register_method(std::string name, MethodHandler handler);
  void register_async_method(std::string name, AsyncMethodHandler handler);
  bool has(std::string_view name) const;
  std::vector<std::string> names() const;

  // Handles one line (one request, a batch, or garbage). `send` gets each response line, without
  // the newline, now or — for async methods — later; a notification (no "id") gets none.
  void handle_line(std::string_view line, const CallContext& ctx,
                   const std::function<void(std::string)>& send) const;

 private:
  struct Entry {
    MethodHandler sync;
    AsyncMethodHandler async;
  };
  // Runs one parsed request; `done` gets the response object, or null for a notification.
  void handle_request(const nlohmann::json& request, const CallContext& ctx,
                      std::function<void(nlohmann::json)> done) const;

  std::map<std::string, Entry, std::less<>> methods_;
};

// Serialises a response or notification; never throws (invalid UTF-8 is replaced).
std::string to_line(const nlohmann::json& message);
nlohmann::json make_error_response(const nlohmann::json& id, const RpcError& error);
nlohmann::json make_notification(std::string_view method, const nlohmann::json& params);

}  // namespace palpa::daemon
