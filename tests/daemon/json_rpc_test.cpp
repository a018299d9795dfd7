// JSON-RPC 2.0 dispatch through MethodRegistry, line in, lines out.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <string>
#include <thread>
#include <vector>

#include "daemon/json_rpc.hpp"

namespace palpa::daemon {
namespace {

using nlohmann::json;

class DaemonJsonRpc : public ::testing::Test {
 protected:
  DaemonJsonRpc() {
    registry_.register_method("add", [](const json& params, const CallContext&) -> RpcResult {
      if (!params.is_array() || params.size() != 2 || !params[0].is_number() ||
          !params[1].is_number()) {
        return fail(invalid_params("add takes two numbers"));
      }
      return json(params[0].get<double>() + params[1].get<double>());
    });
    registry_.register_method("typed", [](const json& params, const CallContext&) -> RpcResult {
      return json(params.at("n").get<int>() * 2);  // a wrong type throws inside nlohmann
    });
    registry_.register_method("fails", [](const json&, const CallContext&) -> RpcResult {
      return fail(operation_failed("gripper not connected", json{{"device", "gripper"}}));
    });
    registry_.register_async_method("later",
                                    [this](const json&, const CallContext&, Responder respond) {
                                      pending_.push_back(std::move(respond));
                                    });
  }

  std::vector<json> call(const std::string& line) {
    std::vector<json> out;
    registry_.handle_line(line, {},
                          [&out](const std::string& s) { out.push_back(json::parse(s)); });
    return out;
  }

  MethodRegistry registry_;
  std::vector<Responder> pending_;
};

TEST_F(DaemonJsonRpc, AnswersAResult) {
  const auto r = call(R"({"jsonrpc":"2.0","id":7,"method":"add","params":[2,3]})");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0], json::parse(R"({"jsonrpc":"2.0","id":7,"result":5.0})"));
}

TEST_F(DaemonJsonRpc, KeepsAStringId) {
  const auto r = call(R"({"jsonrpc":"2.0","id":"a-1","method":"add","params":[1,1]})");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["id"], "a-1");
}

TEST_F(DaemonJsonRpc, MalformedJsonIsAParseError) {
  const auto r = call(R"({"jsonrpc":"2.0","id":1,"method":)");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["error"]["code"], -32700);
  EXPECT_TRUE(r[0]["id"].is_null());
}

TEST_F(DaemonJsonRpc, InvalidRequests) {
  for (const char* line :
       {R"([1])", R"("just a string")", R"({"id":1,"method":"add"})",
        R"({"jsonrpc":"1.0","id":1,"method":"add"})", R"({"jsonrpc":"2.0","id":1,"method":5})",
        R"({"jsonrpc":"2.0","id":1,"method":"add","params":5})",
        R"({"jsonrpc":"2.0","id":{"x":1},"method":"add"})",
        R"({"jsonrpc":"2.0","id":1,"method":"add","parms":[1,2]})"}) {
    SCOPED_TRACE(line);
    auto r = call(line);
    ASSERT_EQ(r.size(), 1u);
    const json& e = r[0].is_array() ? r[0][0] : r[0];
    EXPECT_EQ(e["error"]["code"], -32600);
  }
}

TEST_F(DaemonJsonRpc, UnknownMethod) {
  const auto r = call(R"({"jsonrpc":"2.0","id":2,"method":"explode"})");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(
      r[0],
      json::parse(
          R"({"jsonrpc":"2.0","id":2,"error":{"code":-32601,"message":"method not found: explode"}})"));
}

TEST_F(DaemonJsonRpc, WrongParamsAreInvalidParams) {
  auto r = call(R"({"jsonrpc":"2.0","id":3,"method":"add","params":["a",1]})");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["error"]["code"], -32602);
  EXPECT_EQ(r[0]["error"]["message"], "add takes two numbers");
  // A handler that lets nlohmann throw on a wrong type still gets a -32602, not a crash.
  r = call(R"({"jsonrpc":"2.0","id":4,"method":"typed","params":{"n":"two"}})");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["error"]["code"], -32602);
  r = call(R"({"jsonrpc":"2.0","id":5,"method":"typed","params":{"n":21}})");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["result"], 42);
}

TEST_F(DaemonJsonRpc, OperationErrorsCarryData) {
  const auto r = call(R"({"jsonrpc":"2.0","id":6,"method":"fails"})");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(
      r[0]["error"],
      json::parse(
          R"({"code":-32001,"message":"gripper not connected","data":{"device":"gripper"}})"));
}

TEST_F(DaemonJsonRpc, NotificationsGetNoAnswerEvenWhenWrong) {
  EXPECT_TRUE(call(R"({"jsonrpc":"2.0","method":"add","params":[1,2]})").empty());
  EXPECT_TRUE(call(R"({"jsonrpc":"2.0","method":"explode"})").empty());
}

TEST_F(DaemonJsonRpc, BatchAnswersTogether) {
  const auto r = call(R"([{"jsonrpc":"2.0","id":1,"method":"add","params":[1,2]},
                          {"jsonrpc":"2.0","method":"add","params":[1,2]},
                          {"jsonrpc":"2.0","id":2,"method":"nope"}])");
  ASSERT_EQ(r.size(), 1u);
  ASSERT_TRUE(r[0].is_array());
  ASSERT_EQ(r[0].size(), 2u);
  EXPECT_EQ(r[0][0]["result"], 3.0);
  EXPECT_EQ(r[0][1]["error"]["code"], -32601);
  const auto empty = call("[]");
  ASSERT_EQ(empty.size(), 1u);
  EXPECT_EQ(empty[0]["error"]["code"], -32600);
}

TEST_F(DaemonJsonRpc, AsyncMethodAnswersLaterAndOnce) {
  std::vector<json> out;
  registry_.handle_line(R"({"jsonrpc":"2.0","id":9,"method":"later"})", {},
                        [&out](const std::string& s) { out.push_back(json::parse(s)); });
  EXPECT_TRUE(out.empty());
  ASSERT_EQ(pending_.size(), 1u);
  pending_[0](json("done"));
  pending_[0](json("again"));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], json::parse(R"({"jsonrpc":"2.0","id":9,"result":"done"})"));
}

// Issue 16 item 5: an answer prepared on another thread (as palpad's worker prepares an export) is
// the same line the io thread would have made, once, and errors and notifications go the usual way.
TEST_F(DaemonJsonRpc, AnAnswerPreparedOnAnotherThreadIsTheSameLine) {
  std::vector<std::string> lines;
  const auto send = [&lines](const std::string& s) { lines.push_back(s); };
  registry_.handle_line(R"({"jsonrpc":"2.0","id":"a","method":"later"})", {}, send);
  registry_.handle_line(R"({"jsonrpc":"2.0","id":"b","method":"later"})", {}, send);
  registry_.handle_line(R"({"jsonrpc":"2.0","id":"c","method":"later"})", {}, send);
  registry_.handle_line(R"({"jsonrpc":"2.0","method":"later"})", {}, send);  // a notification
  ASSERT_EQ(pending_.size(), 4u);
  const json result = {{"trace", std::string(1000, 'x')}, {"run_id", 3}};
  PreparedAnswer prepared;
  std::thread([&] { prepared = pending_[0].prepare(result); }).join();
  EXPECT_FALSE(prepared.line.empty());
  pending_[0](std::move(prepared));
  pending_[0](json("again"));  // answered once
  pending_[1](result);         // the usual way, for comparison
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], to_line(json{{"jsonrpc", "2.0"}, {"id", "a"}, {"result", result}}));
  EXPECT_EQ(json::parse(lines[0])["result"], json::parse(lines[1])["result"]);
  // An error is not prepared: it is answered as before.
  PreparedAnswer error = pending_[2].prepare(fail(operation_failed("no such run")));
  EXPECT_TRUE(error.line.empty());
  pending_[2](std::move(error));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(json::parse(lines[2])["error"]["message"], "no such run");
  // A notification gets no answer, prepared or not.
  pending_[3](pending_[3].prepare(result));
  EXPECT_EQ(lines.size(), 3u);
}

TEST_F(DaemonJsonRpc, RegistryListsNamesAndRefusesDuplicates) {
  EXPECT_TRUE(registry_.has("add"));
  EXPECT_FALSE(registry_.has("sub"));
  EXPECT_EQ(registry_.names(), (std::vector<std::string>{"add", "fails", "later", "typed"}));
  EXPECT_THROW(registry_.register_method(
                   "add", [](const json&, const CallContext&) -> RpcResult { return json(); }),
               std::logic_error);
}

TEST_F(DaemonJsonRpc, NoParamsHelper) {
  EXPECT_TRUE(expect_no_params("status", nullptr).ok());
  EXPECT_TRUE(expect_no_params("status", json::object()).ok());
  const auto bad = expect_no_params("status", json{{"verbose", true}});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, -32602);
  EXPECT_EQ(bad.error().message, "status takes no parameters");
}

// Roles and bounds (issue 16): the registry checks a method's role before its handler runs.
class DaemonJsonRpcAccess : public ::testing::Test {
 protected:
  DaemonJsonRpcAccess() {
    registry_.register_method(
        "read", [](const json&, const CallContext&) -> RpcResult { return json("data"); },
        observer_access(true));
    registry_.register_method("move", [this](const json&, const CallContext&) -> RpcResult {
      ++moves_;
      return json(true);
    });  // registered without a role: an operator's
    MethodAccess stop = operator_access(true);
    stop.also_admits = [this](const CallContext&) { return owner_; };
    stop.also_admits_text = "or to be the client that started the run";
    registry_.register_method(
        "stop", [](const json&, const CallContext&) -> RpcResult { return json("stopped"); }, stop);
    registry_.register_method("big", [](const json& params, const CallContext&) -> RpcResult {
      return json(std::string(params.at(0).get<std::size_t>(), 'x'));
    });
    registry_.set_operator_group("palpa-operators");
    registry_.set_limits({.max_answer_bytes = 4096, .max_batch = 3});
  }

  std::vector<json> call(const std::string& line, const CallContext& ctx) {
    std::vector<json> out;
    bool finished = false;
    registry_.handle_line(
        line, ctx, [&out](const std::string& s) { out.push_back(json::parse(s)); },
        [&finished] { finished = true; });
    EXPECT_TRUE(finished) << line;
    return out;
  }

  MethodRegistry registry_;
  int moves_ = 0;
  bool owner_ = false;
};

TEST_F(DaemonJsonRpcAccess, AnObserverIsRefusedAnOperatorsMethodWithTheRoleNamed) {
  CallContext observer;
  observer.role = Role::kObserver;
  auto r = call(R"({"jsonrpc":"2.0","id":1,"method":"move"})", observer);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["error"]["code"], -32002);
  EXPECT_EQ(r[0]["error"]["message"],
            "move needs the operator role (api.operator_group: palpa-operators)");
  EXPECT_EQ(moves_, 0);
  r = call(R"({"jsonrpc":"2.0","id":2,"method":"read"})", observer);
  EXPECT_EQ(r[0]["result"], "data");
  r = call(R"({"jsonrpc":"2.0","id":3,"method":"move"})", CallContext{});
  EXPECT_EQ(r[0]["result"], true);
  EXPECT_EQ(moves_, 1);
  EXPECT_EQ(registry_.names_for(Role::kObserver), std::vector<std::string>{"read"});
}

TEST_F(DaemonJsonRpcAccess, AlsoAdmitsLetsTheRunsOwnerStopIt) {
  CallContext observer;
  observer.role = Role::kObserver;
  auto r = call(R"({"jsonrpc":"2.0","id":1,"method":"stop"})", observer);
  EXPECT_EQ(r[0]["error"]["message"],
            "stop needs the operator role or to be the client that started the run "
            "(api.operator_group: palpa-operators)");
  owner_ = true;
  r = call(R"({"jsonrpc":"2.0","id":2,"method":"stop"})", observer);
  EXPECT_EQ(r[0]["result"], "stopped");
}

TEST_F(DaemonJsonRpcAccess, TheAbortSlotAdmitsOnlyItsMethods) {
  CallContext slot;
  slot.abort_slot = true;  // even an operator's connection
  auto r = call(R"({"jsonrpc":"2.0","id":1,"method":"move"})", slot);
  EXPECT_EQ(r[0]["error"]["code"], -32002);
  EXPECT_EQ(r[0]["error"]["message"],
            "move: this connection is in the slot kept for abort (api.max_clients clients are "
            "connected); it may call only read, stop");
  r = call(R"({"jsonrpc":"2.0","id":2,"method":"stop"})", slot);
  EXPECT_EQ(r[0]["result"], "stopped");
}

TEST_F(DaemonJsonRpcAccess, AnAnswerOverTheBoundIsAnErrorNamingIt) {
  auto r = call(R"({"jsonrpc":"2.0","id":1,"method":"big","params":[100]})", CallContext{});
  EXPECT_EQ(r[0]["result"].get<std::string>().size(), 100u);
  r = call(R"({"jsonrpc":"2.0","id":2,"method":"big","params":[5000]})", CallContext{});
  EXPECT_EQ(r[0]["id"], 2);
  EXPECT_EQ(r[0]["error"]["code"], -32003);
  EXPECT_NE(r[0]["error"]["message"].get<std::string>().find("api.max_answer_bytes is 4096"),
            std::string::npos)
      << r[0].dump();
  // A batch's answers count together: the third 1500-byte answer would pass 4096.
  r = call(R"([{"jsonrpc":"2.0","id":1,"method":"big","params":[1500]},)"
           R"({"jsonrpc":"2.0","id":2,"method":"big","params":[1500]},)"
           R"({"jsonrpc":"2.0","id":3,"method":"big","params":[1500]}])",
           CallContext{});
  ASSERT_EQ(r.size(), 1u);
  ASSERT_EQ(r[0].size(), 3u);
  EXPECT_TRUE(r[0][0].contains("result"));
  EXPECT_TRUE(r[0][1].contains("result"));
  EXPECT_EQ(r[0][2]["id"], 3);
  EXPECT_EQ(r[0][2]["error"]["code"], -32003);
  EXPECT_LE(to_line(r[0]).size(), 4096u);
}

TEST_F(DaemonJsonRpcAccess, APreparedAnswerOverTheBoundIsAnErrorNamingIt) {
  std::vector<Responder> pending;
  registry_.register_async_method(
      "prepared",
      [&pending](const json&, const CallContext&, Responder r) { pending.push_back(std::move(r)); },
      observer_access());
  std::vector<json> out;
  registry_.handle_line(R"({"jsonrpc":"2.0","id":7,"method":"prepared"})", CallContext{},
                        [&out](const std::string& s) { out.push_back(json::parse(s)); });
  ASSERT_EQ(pending.size(), 1u);
  pending[0](pending[0].prepare(json(std::string(5000, 'y'))));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0]["id"], 7);
  EXPECT_EQ(out[0]["error"]["code"], -32003) << out[0].dump();
}

TEST_F(DaemonJsonRpcAccess, ABatchIsBoundedInCount) {
  const std::string c = R"({"jsonrpc":"2.0","id":1,"method":"read"})";
  auto r = call("[" + c + "," + c + "," + c + "]", CallContext{});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].size(), 3u);
  r = call("[" + c + "," + c + "," + c + "," + c + "]", CallContext{});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0]["error"]["code"], -32600);
  EXPECT_EQ(r[0]["error"]["message"], "invalid request: a batch of 4 calls; api.max_batch is 3");
}

}  // namespace
}  // namespace palpa::daemon
