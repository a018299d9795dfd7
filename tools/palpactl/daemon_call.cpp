#include "tools/palpactl/daemon_call.hpp"

#include <iostream>
#include <utility>

namespace palpactl {

int report(const std::string& what, const RpcFailure& failure) {
  if (failure.kind == RpcFailure::Kind::kRpc) {
    // palpad's own message names the method and what it was asked ("run 42: no such run").
    std::cerr << "palpactl: " << failure.message << "\n";
  } else {
    std::cerr << "palpactl: " << what << ": " << failure.message << "\n";
  }
  return exit_code_for(failure);
}

int call_palpad(const GlobalOptions& global, const DaemonCall& call, const ResultPrinter& print) {
  auto client = RpcClient::connect(global.socket);
  if (!client) {
    // The message already names palpad and its socket.
    std::cerr << "palpactl: " << client.error().message << "\n";
    return exit_code_for(client.error());
  }
  if (call.before) {
    if (const int rc = call.before(*client); rc != kOk) {
      return rc;
    }
  }
  auto result = client->call(call.method, call.params, call.timeout);
  if (call.after) {
    call.after();
  }
  if (!result) {
    return report(call.what.empty() ? call.method : call.what, result.error());
  }
  return print(*result);
}

ResultPrinter json_or(const GlobalOptions& global,
                      std::function<void(std::ostream& out, const nlohmann::json& result)> human) {
  return [&global, human = std::move(human)](const nlohmann::json& result) {
    if (global.json) {
      std::cout << result.dump() << "\n";
    } else {
      human(std::cout, result);
    }
    return kOk;
  };
}

}  // namespace palpactl
