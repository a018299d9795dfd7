// How a palpactl command talks to palpad: connect to --socket, call one method, report a failure
// once on stderr with the exit code of interfaces.md (3: palpad not reachable or not answering,
// 1: it answered with an error), else print the result. Every daemon command goes through here.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>
#include <string>

#include "tools/palpactl/command.hpp"
#include "tools/palpactl/rpc_client.hpp"

namespace palpactl {

// Prints "palpactl: WHAT: message" (palpad's error: "palpactl: message", which names the call
// itself) and returns the failure's exit code.
int report(const std::string& what, const RpcFailure& failure);

struct DaemonCall {
  std::string method{};
  nlohmann::json params = nullptr;
  std::chrono::milliseconds timeout = std::chrono::seconds(10);
  // Names the call in an error message of palpactl's own (no answer in time, not JSON-RPC),
  // "palpactl: WHAT: ..."; the method's name when empty.
  std::string what{};
  // Runs on the connection before the call (explore subscribes to the progress here); a non-zero
  // return is the exit code, and the call is not made.
  std::function<int(RpcClient&)> before{};
  // Runs once the call has ended, failed or not, before anything is printed (explore ends its
  // progress line here).
  std::function<void()> after{};
};

using ResultPrinter = std::function<int(const nlohmann::json& result)>;

// Connects, makes the call and returns what `print` returns for its result. A connection that
// fails is reported as "palpactl: cannot reach palpad at SOCKET: reason".
int call_palpad(const GlobalOptions& global, const DaemonCall& call, const ResultPrinter& print);

// The printer of most commands: with --json the result as one line, else `human`; exit code 0.
ResultPrinter json_or(const GlobalOptions& global,
                      std::function<void(std::ostream& out, const nlohmann::json& result)> human);

}  // namespace palpactl
