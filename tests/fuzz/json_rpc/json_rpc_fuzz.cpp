// libFuzzer target: the JSON-RPC request path of palpad's socket — lines cut as the server cuts
// them, each parsed and dispatched by the real MethodRegistry (daemon/json_rpc.cpp) to a fake
// service: palpad's method names with the real parameter checks (daemon/exploration/rpc_params.cpp,
// expect_no_params) and handlers that only validate. Whatever arrives must give a well-formed
// JSON-RPC answer (or none for a notification), never a crash or an exception.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>

#include "daemon/exploration/rpc_params.hpp"
#include "daemon/json_rpc.hpp"

using namespace palpa::daemon;
using nlohmann::json;

namespace {

class FakePeer final : public RpcPeer {
 public:
  std::uint64_t id() const override { return 7; }
  PeerCredentials credentials() const override { return {}; }
  bool connected() const override { return true; }
  bool notify(std::string_view /*method*/, const json& /*params*/) override { return true; }
};

// A checked result becomes the answer: the parsed value, or the parser's error.
template <typename R>
RpcResult answer(const R& parsed) {
  if (!parsed) {
    return palpa::fail(parsed.error());
  }
  return json{{"valid", true}};
}

MethodRegistry make_registry() {
  MethodRegistry m;
  for (const char* name : {"status", "version", "subscribe"}) {
    m.register_method(name, [name](const json& params, const CallContext&) -> RpcResult {
      return answer(expect_no_params(name, params));
    });
  }
  m.register_method("abort", [](const json& params, const CallContext&) -> RpcResult {
    return answer(parse_abort_params(params));
  });
  m.register_async_method("explore", [](const json& params, const CallContext&, Responder r) {
    r(answer(parse_explore_params(params)));
  });
  for (const char* name : {"calibrate_pad", "runs"}) {
    m.register_async_method(name, [name](const json& params, const CallContext&, Responder r) {
      r(answer(expect_no_params(name, params)));
    });
  }
  m.register_async_method("ack_fault", [](const json& params, const CallContext&, Responder r) {
    r(answer(parse_ack_fault_params(params)));
  });
  m.register_async_method("run", [](const json& params, const CallContext&, Responder r) {
    r(answer(parse_run_id_params("run", params)));
  });
  // As palpad answers export: prepared (serialised) first, as its worker thread does.
  m.register_async_method("export", [](const json& params, const CallContext&, Responder r) {
    r(r.prepare(answer(parse_run_id_params("export", params))));
  });
  m.register_async_method("recognize", [](const json& params, const CallContext&, Responder r) {
    // Answered twice: the second call must do nothing (Responder's contract).
    r(answer(parse_recognize_params(params)));
    r(answer(parse_recognize_params(params)));
  });
  return m;
}

bool is_response(const json& j) {
  return j.is_object() && j.value("jsonrpc", "") == "2.0" && j.contains("id") &&
         (j.contains("result") != j.contains("error"));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const MethodRegistry registry = make_registry();
  const CallContext ctx{std::make_shared<FakePeer>()};
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  std::size_t start = 0;
  while (start <= input.size()) {
    std::size_t end = input.find('\n', start);
    if (end == std::string_view::npos) {
      end = input.size();
    }
    registry.handle_line(input.substr(start, end - start), ctx, [](std::string line) {
      // Every answer line is JSON: one response, or a non-empty batch of them.
      const json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
      if (j.is_array()) {
        if (j.empty()) {
          std::abort();
        }
        for (const auto& r : j) {
          if (!is_response(r)) {
            std::abort();
          }
        }
      } else if (!is_response(j)) {
        std::abort();
      }
    });
    start = end + 1;
  }
  return 0;
}
