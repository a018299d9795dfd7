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

Responder::Responder(std::function<void(RpcResult)> send)
    : state_(std::make_shared<State>(State{std::move(send), nullptr, nullptr})) {}

Responder::Responder(std::function<void(RpcResult)> send,
                     std::function<void(PreparedAnswer)> send_line, json id)
    : state_(std::make_shared<State>(State{std::move(send), std::move(send_line), std::move(id)})) {
}

void Responder::operator()(RpcResult result) const {
  if (state_ && !state_->done && state_->send) {
    state_->done = true;
    auto send = std::move(state_->send);
    state_->send_line = nullptr;
    send(std::move(result));
  }
}

void Responder::operator()(PreparedAnswer answer) const {
  if (answer.line.empty()) {
    (*this)(std::move(answer.result));
    return;
  }
  if (state_ && !state_->done && state_->send_line) {
    state_->done = true;
    auto send_line = std::move(state_->send_line);
    state_->send = nullptr;
    send_line(std::move(answer));
  }
}

PreparedAnswer Responder::prepare(RpcResult result) const {
  PreparedAnswer a;
  if (!state_ || !state_->send_line || !result) {
    a.result = std::move(result);  // errors are small: answered the usual way
    return a;
  }
  a.id = state_->id;
  a.line = to_line(make_result_response(state_->id, std::move(result).value()));
  return a;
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

json make_result_response(const json& id, json result) {
  return {{"jsonrpc", "2.0"}, {"id", id}, {"result", std::move(result)}};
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

std::string_view to_string(Role role) {
  return role == Role::kOperator ? "operator" : "observer";
}

MethodAccess observer_access(bool abort_slot) {
  MethodAccess a;
  a.role = Role::kObserver;
  a.abort_slot = abort_slot;
  return a;
}

MethodAccess operator_access(bool abort_slot) {
  MethodAccess a;
  a.role = Role::kOperator;
  a.abort_slot = abort_slot;
  return a;
}

void MethodRegistry::register_method(std::string name, MethodHandler handler, MethodAccess access) {
  if (!methods_.emplace(name, Entry{std::move(handler), {}, std::move(access)}).second) {
    throw std::logic_error("JSON-RPC method registered twice: " + name);
  }
}

void MethodRegistry::register_async_method(std::string name, AsyncMethodHandler handler,
                                           MethodAccess access) {
  if (!methods_.emplace(name, Entry{{}, std::move(handler), std::move(access)}).second) {
    throw std::logic_error("JSON-RPC method registered twice: " + name);
  }
}

std::vector<std::string> MethodRegistry::names_for(Role role) const {
  std::vector<std::string> out;
  for (const auto& [name, entry] : methods_) {
    if (role == Role::kOperator || entry.access.role == Role::kObserver) {
      out.push_back(name);
    }
  }
  return out;
}

std::optional<RpcError> MethodRegistry::refusal(const std::string& method, const Entry& entry,
                                                const CallContext& ctx) const {
  if (ctx.abort_slot && !entry.access.abort_slot) {
    std::string allowed;
    for (const auto& [name, e] : methods_) {
      if (e.access.abort_slot) {
        allowed += (allowed.empty() ? "" : ", ") + name;
      }
    }
    return RpcError{kNotPermitted,
                    method +
                        ": this connection is in the slot kept for abort (api.max_clients "
                        "clients are connected); it may call only " +
                        allowed,
                    nullptr};
  }
  if (ctx.role == Role::kOperator || entry.access.role == Role::kObserver) {
    return std::nullopt;
  }
  if (entry.access.also_admits && entry.access.also_admits(ctx)) {
    return std::nullopt;
  }
  std::string message = method + " needs the operator role";
  if (!entry.access.also_admits_text.empty()) {
    message += " " + entry.access.also_admits_text;
  }
  message += operator_group_.empty()
                 ? " (api.operator_group is not set: only root and palpad's own user are operators)"
                 : " (api.operator_group: " + operator_group_ + ")";
  return RpcError{kNotPermitted, std::move(message),
                  json{{"role", to_string(ctx.role)}, {"needs", to_string(entry.access.role)}}};
}

std::string MethodRegistry::bounded_line(std::string line, const json& id) const {
  if (line.size() <= limits_.max_answer_bytes) {
    return line;
  }
  return to_line(make_error_response(
      id, {kAnswerTooLarge,
           "answer too large: " + std::to_string(line.size()) + " bytes, api.max_answer_bytes is " +
               std::to_string(limits_.max_answer_bytes),
           nullptr}));
}

std::string MethodRegistry::bounded_line(const json& response) const {
  return bounded_line(to_line(response),
                      response.is_object() ? response.value("id", json()) : json());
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

void MethodRegistry::handle_request(
    const json& request, const CallContext& ctx,
    const std::function<void(std::string, const json&)>& done) const {
  // Every answer leaves as a line within api.max_answer_bytes; "" for a notification.
  const auto done_json = [this, done](const json& response) {
    done(response.is_null() ? std::string() : bounded_line(response),
         response.is_object() ? response.value("id", json()) : json());
  };
  // §4: a request is an object with "jsonrpc": "2.0", a string "method", optional structured
  // "params" and an optional "id" (string, number or null). Without "id" it is a notification.
  if (!request.is_object()) {
    done_json(make_error_response(
        nullptr, {kInvalidRequest, "invalid request: not a JSON object", nullptr}));
    return;
  }
  const auto id_it = request.find("id");
  const bool has_id = id_it != request.end();
  json id = nullptr;
  if (has_id) {
    if (id_it->is_string() || id_it->is_number() || id_it->is_null()) {
      id = *id_it;
    } else {
      done_json(make_error_response(
          nullptr, {kInvalidRequest, "invalid request: \"id\" must be a string, a number or null",
                    nullptr}));
      return;
    }
  }
  auto reply_error = [&](const RpcError& e) {
    done_json(has_id ? make_error_response(id, e) : json(nullptr));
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
  if (auto refused = refusal(method, entry->second, ctx)) {
    reply_error(*refused);
    return;
  }
  auto finish = [has_id, id, done_json](RpcResult result) {
    if (!has_id) {
      done_json(nullptr);
    } else if (result) {
      done_json(make_result_response(id, std::move(result).value()));
    } else {
      done_json(make_error_response(id, result.error()));
    }
  };
  // Handlers validate their params; nlohmann's accessors throw on a wrong type, which is the
  // client's error, so it is answered as such rather than allowed to escape the event loop.
  try {
    if (entry->second.sync) {
      finish(entry->second.sync(params, ctx));
    } else {
      // A call with an id may be answered with a line prepared off the io thread.
      auto send_line = [this, done](PreparedAnswer a) {
        done(bounded_line(std::move(a.line), a.id), a.id);
      };
      entry->second.async(params, ctx,
                          has_id ? Responder(finish, send_line, id) : Responder(finish));
    }
  } catch (const json::exception& e) {
    finish(fail(invalid_params(std::string("invalid params: ") + e.what())));
  } catch (const std::exception& e) {
    spdlog::error("api: method {} failed: {}", method, e.what());
    finish(fail(RpcError{kInternalError, std::string("internal error: ") + e.what(), nullptr}));
  }
}

void MethodRegistry::handle_line(std::string_view line, const CallContext& ctx,
                                 const std::function<void(std::string)>& send,
                                 const std::function<void()>& finished) const {
  const auto finish_line = [finished] {
    if (finished) {
      finished();
    }
  };
  json message = json::parse(line.begin(), line.end(), nullptr, false);
  if (message.is_discarded()) {
    send(to_line(
        make_error_response(nullptr, {kParseError, "parse error: not valid JSON", nullptr})));
    finish_line();
    return;
  }
  if (!message.is_array()) {
    handle_request(message, ctx, [send, finish_line](std::string answer, const json& /*id*/) {
      if (!answer.empty()) {
        send(std::move(answer));
      }
      finish_line();
    });
    return;
  }
  // §6 batch: the responses go back together in one array, once every call has answered.
  if (message.empty()) {
    send(to_line(
        make_error_response(nullptr, {kInvalidRequest, "invalid request: empty batch", nullptr})));
    finish_line();
    return;
  }
  if (message.size() > limits_.max_batch) {
    send(to_line(make_error_response(
        nullptr, {kInvalidRequest,
                  "invalid request: a batch of " + std::to_string(message.size()) +
                      " calls; api.max_batch is " + std::to_string(limits_.max_batch),
                  nullptr})));
    finish_line();
    return;
  }
  // Each response is serialised as it arrives and counted against api.max_answer_bytes: the
  // batch's answer as a whole stays within the bound (a response that would pass it is replaced by
  // an error naming the bound), so a batch of exports cannot make palpad hold gigabytes.
  struct Batch {
    std::string joined;
    std::size_t count = 0;
    std::size_t pending = 0;
    std::function<void(std::string)> send;
    std::function<void()> finished;
  };
  auto batch = std::make_shared<Batch>();
  batch->pending = message.size();
  batch->send = send;
  batch->finished = finish_line;
  for (const auto& request : message) {
    handle_request(request, ctx, [this, batch](std::string answer, const json& id) {
      if (!answer.empty()) {
        if (batch->joined.size() + answer.size() + 2 > limits_.max_answer_bytes) {
          answer = to_line(make_error_response(
              id, {kAnswerTooLarge,
                   "answer too large: the batch's answer would pass api.max_answer_bytes (" +
                       std::to_string(limits_.max_answer_bytes) + ")",
                   nullptr}));
        }
        batch->joined += batch->count++ == 0 ? "[" : ",";
        batch->joined += answer;
      }
      if (--batch->pending == 0) {
        if (batch->count > 0) {
          batch->joined += "]";
          batch->send(std::move(batch->joined));
        }
        batch->finished();
      }
    });
  }
}

}  // namespace palpa::daemon
