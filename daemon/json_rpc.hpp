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
#include <optional>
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
  kNotPermitted = -32002,     // the caller's role (or the abort slot) does not admit the method
  kAnswerTooLarge = -32003,   // the answer would exceed api.max_answer_bytes
};

// Who may call what (docs/interfaces.md "Roles"). An observer reads; an operator also moves the
// robot. A connection's role is decided once, at accept, from SO_PEERCRED (api_server.cpp).
enum class Role { kObserver, kOperator };
std::string_view to_string(Role role);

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
  // dropped for not reading (as far as the caller's thread knows yet: a client that goes while the
  // notification is on its way does not get it).
  virtual bool notify(std::string_view method, const nlohmann::json& params) = 0;
  // The client waits for notifications (`subscribe`): silence is not idleness (api.idle_timeout_s).
  virtual void waits_for_notifications() {}
};

struct CallContext {
  std::shared_ptr<RpcPeer> peer;  // null in calls that do not come from a connection
  // Calls that do not come from a connection are palpad's own (and the unit tests'): operator.
  Role role = Role::kOperator;
  // The connection was admitted into the slot kept for `abort` above api.max_clients: only the
  // methods registered with `abort_slot` may be called on it.
  bool abort_slot = false;
};

// An answer serialised where it was made (palpad's worker thread): for a call from a connection,
// its whole response line, so that the io thread, which answers FRI, only hands it to the socket
// thread — a multi-MB `export` is never dumped there (issue 16 item 5). Made by
// Responder::prepare().
struct PreparedAnswer {
  std::string line;                     // the response line; empty: use `result`
  nlohmann::json id;                    // the call's id, for an error naming api.max_answer_bytes
  RpcResult result = fail(RpcError{});  // without a line (palpad's own calls, notifications)
};

// Answers a call that finishes later. Call it once; later calls, and calls after the client has
// gone, do nothing.
class Responder {
 public:
  explicit Responder(std::function<void(RpcResult)> send);
  // A call from a connection: `send_line` takes a prepared response line; `id` is the call's.
  Responder(std::function<void(RpcResult)> send, std::function<void(PreparedAnswer)> send_line,
            nlohmann::json id);
  void operator()(RpcResult result) const;
  void operator()(PreparedAnswer answer) const;
  // Serialises `result` as this call's answer on the calling thread (it only reads what the
  // constructor set, so a worker thread may call it); hand the value to operator() on the io
  // thread.
  PreparedAnswer prepare(RpcResult result) const;

 private:
  struct State {
    std::function<void(RpcResult)> send;
    std::function<void(PreparedAnswer)> send_line;  // empty: no prepared lines
    nlohmann::json id;
    bool done = false;
  };
  std::shared_ptr<State> state_;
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

// Who may call a method: part of its registration, checked before its handler runs. A method
// registered without saying is an operator's.
struct MethodAccess {
  Role role = Role::kOperator;
  // Callable on a connection in the reserved abort slot (abort, status, version).
  bool abort_slot = false;
  // Also admits a caller below `role` when it returns true (abort: the client that started the
  // run). Called on the io thread; must be quick.
  std::function<bool(const CallContext&)> also_admits;
  // Said in the refusal after the role ("or be the client that started the run").
  std::string also_admits_text;
};

MethodAccess observer_access(bool abort_slot = false);
MethodAccess operator_access(bool abort_slot = false);

// The bounds of one line's answer (docs/interfaces.md, api.max_answer_bytes / api.max_batch).
struct AnswerLimits {
  std::size_t max_answer_bytes = std::size_t{8} << 20;
  std::size_t max_batch = 64;
};

class MethodRegistry {
 public:
  // Registering a name twice is a programming error: std::logic_error (at start-up only).
  void register_method(std::string name, MethodHandler handler, MethodAccess access = {});
  void register_async_method(std::string name, AsyncMethodHandler handler,
                             MethodAccess access = {});
  bool has(std::string_view name) const;
  std::vector<std::string> names() const;
  // The methods each role may call, for the docs and `version`.
  std::vector<std::string> names_for(Role role) const;

  // Named in a refusal, so that the operator knows what to change ("api.operator_group: NAME").
  void set_operator_group(std::string group) { operator_group_ = std::move(group); }
  void set_limits(AnswerLimits limits) { limits_ = limits; }
  const AnswerLimits& limits() const { return limits_; }

  // Handles one line (one request, a batch, or garbage). `send` gets each response line, without
  // the newline, now or — for async methods — later; a notification (no "id") gets none.
  // `finished`, if given, is called once every call of the line has been handled (answered or, for
  // a notification, run): the connection's idle clock does not run while a call is pending.
  void handle_line(std::string_view line, const CallContext& ctx,
                   const std::function<void(std::string)>& send,
                   const std::function<void()>& finished = {}) const;

 private:
  struct Entry {
    MethodHandler sync;
    AsyncMethodHandler async;
    MethodAccess access;
  };
  // Null when ctx may call the method, else the refusal.
  std::optional<RpcError> refusal(const std::string& method, const Entry& entry,
                                  const CallContext& ctx) const;
  // The response line, or an error response naming the bound if it is longer.
  std::string bounded_line(const nlohmann::json& response) const;
  // A prepared line within the bound, or an error response for `id` naming it.
  std::string bounded_line(std::string line, const nlohmann::json& id) const;
  // Runs one parsed request; `done` gets the response line ("" for a notification) and the id.
  void handle_request(const nlohmann::json& request, const CallContext& ctx,
                      const std::function<void(std::string, const nlohmann::json&)>& done) const;

  std::map<std::string, Entry, std::less<>> methods_;
  std::string operator_group_;
  AnswerLimits limits_;
};

// Serialises a response or notification; never throws (invalid UTF-8 is replaced).
std::string to_line(const nlohmann::json& message);
nlohmann::json make_result_response(const nlohmann::json& id, nlohmann::json result);
nlohmann::json make_error_response(const nlohmann::json& id, const RpcError& error);
nlohmann::json make_notification(std::string_view method, const nlohmann::json& params);

}  // namespace palpa::daemon
