#include "daemon/json_rpc.hpp"

#include <spdlog/spdlog.h>

#include <stdexcept>

namespace palpa::daemon {

using nlohmann::json;

RpcError invalid_params(std::string message) {
  return RpcError{kInvalidParams, std::move(message), nullptr};
}

RpcError operation_failed(std::string message, json data) {
  return RpcError{kOperationFailed, std::move(message), std::move(data)};
}

void Responder::operator()(RpcResult result) const {
  if (send_ && *send_) {
    auto send = std::move(*send_);
    *send_ = nullptr;
    send(std::move(result));
  }
}

bool no_params(const json& params) {
  return params.is_null() || (params.is_object() && params.empty()) ||
         (params.is_array() && params.empty());
}

Result<void, RpcError> expect_no_params(std::string_view method, const json& params) {
  if (no_params(params)) {
    return {};
  }
  return fail(invalid_params(std::string(method) + " takes no parameters"));
}

std::string to_line(const json& message) {
  return message.dump(-1, ' ', false, json::error_handler_t::replace);
}

json make_error_response(const json& id, const RpcError& error) {
  json e = {{"code", error.code}, {"message", error.message}};
  if (!error.data.is_null()) {
    e["data"] = error.data;
  }
  return {{"jsonrpc", "2.0"}, {"id", id}, {"error", std::move(e)}};
}

json make_notification(std::string_view method, const json& params) {
  return {{"jsonrpc", "2.0"}, {"method", method}, {"params", params}};
}

void MethodRegistry::register_method(std::string name, MethodHandler handler) {
  if (!methods_.emplace(name, Entry{std::move(handler), {}}).second) {
    throw std::logic_error("JSON-RPC method registered twice: " + name);
  }
}

void MethodRegistry::register_async_method(std::string name, AsyncMethodHandler handler) {
  if (!methods_.emplace(name, Entry{{}, std::move(handler)}).second) {
    throw std::logic_error("JSON-RPC method registered twice: " + name);
  }
}

bool MethodRegistry::has(std::string_view name) const {
  return methods_.find(name) != methods_.end();
}

std::vector<std::string> MethodRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, entry] : methods_) {
    out.push_back(name);
  }
  return out;
}

void MethodRegistry::handle_request(const json& request, const CallContext& ctx,
                                    std::function<void(json)> done) const {
  // §4: a request is an object with "jsonrpc": "2.0", a string "method", optional structured
  // "params" and an optional "id" (string, number or null). Without "id" it is a notification.
  if (!request.is_object()) {
    done(make_error_response(nullptr,
                             {kInvalidRequest, "invalid request: not a JSON object", nullptr}));
    return;
  }
  const auto id_it = request.find("id");
  const bool has_id = id_it != request.end();
  json id = nullptr;
  if (has_id) {
    if (id_it->is_string() || id_it->is_number() || id_it->is_null()) {
      id = *id_it;
    } else {
      done(make_error_response(
          nullptr, {kInvalidRequest, "invalid request: \"id\" must be a string, a number or null",
                    nullptr}));
      return;
    }
  }
  auto reply_error = [&](const RpcError& e) {
    done(has_id ? make_error_response(id, e) : json(nullptr));
  };
  const auto version = request.find("jsonrpc");
  if (version == request.end() || !version->is_string() || *version != "2.0") {
    reply_error({kInvalidRequest, "invalid request: \"jsonrpc\" must be \"2.0\"", nullptr});
    return;
  }
  const auto method_it = request.find("method");
  if (method_it == request.end() || !method_it->is_string()) {
    reply_error({kInvalidRequest, "invalid request: \"method\" must be a string", nullptr});
    return;
  }
  json params = nullptr;
  if (const auto p = request.find("params"); p != request.end()) {
    if (!p->is_object() && !p->is_array()) {
      reply_error(
          {kInvalidRequest, "invalid request: \"params\" must be an object or an array", nullptr});
      return;
    }
    params = *p;
  }
  for (const auto& [key, value] : request.items()) {
    if (key != "jsonrpc" && key != "method" && key != "params" && key != "id") {
      reply_error({kInvalidRequest, "invalid request: unknown member \"" + key + "\"", nullptr});
      return;
    }
  }
  const std::string& method = method_it->get_ref<const std::string&>();
  const auto entry = methods_.find(method);
  if (entry == methods_.end()) {
    reply_error({kMethodNotFound, "method not found: " + method, nullptr});
    return;
  }
  auto finish = [has_id, id, done](RpcResult result) {
    if (!has_id) {
      done(nullptr);
    } else if (result) {
      done(json{{"jsonrpc", "2.0"}, {"id", id}, {"result", std::move(result).value()}});
    } else {
      done(make_error_response(id, result.error()));
    }
  };
  // Handlers validate their params; nlohmann's accessors throw on a wrong type, which is the
  // client's error, so it is answered as such rather than allowed to escape the event loop.
  try {
    if (entry->second.sync) {
      finish(entry->second.sync(params, ctx));
    } else {
      entry->second.async(params, ctx, Responder(finish));
    }
  } catch (const json::exception& e) {
    finish(fail(invalid_params(std::string("invalid params: ") + e.what())));
  } catch (const std::exception& e) {
    spdlog::error("api: method {} failed: {}", method, e.what());
    finish(fail(RpcError{kInternalError, std::string("internal error: ") + e.what(), nullptr}));
  }
}

void MethodRegistry::handle_line(std::string_view line, const CallContext& ctx,
                                 const std::function<void(std::string)>& send) const {
  json message = json::parse(line.begin(), line.end(), nullptr, false);
  if (message.is_discarded()) {
    send(to_line(
        make_error_response(nullptr, {kParseError, "parse error: not valid JSON", nullptr})));
    return;
  }
  if (!message.is_array()) {
    handle_request(message, ctx, [send](const json& response) {
      if (!response.is_null()) {
        send(to_line(response));
      }
    });
    return;
  }
  // §6 batch: the responses go back together in one array, once every call has answered.
  if (message.empty()) {
    send(to_line(
        make_error_response(nullptr, {kInvalidRequest, "invalid request: empty batch", nullptr})));
    return;
  }
  struct Batch {
    std::vector<json> responses;
    std::size_t pending = 0;
    std::function<void(std::string)> send;
  };
  auto batch = std::make_shared<Batch>();
  batch->pending = message.size();
  batch->send = send;
  for (const auto& request : message) {
    handle_request(request, ctx, [batch](json response) {
      if (!response.is_null()) {
        batch->responses.push_back(std::move(response));
      }
      if (--batch->pending == 0 && !batch->responses.empty()) {
        batch->send(to_line(json(std::move(batch->responses))));
      }
    });
  }
}

}  // namespace palpa::daemon
