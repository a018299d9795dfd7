// palpactl's RpcClient against palpad's ApiServer in-process: calls, errors, notifications sent
// by a registered method (as `subscribe` will), and the failures that map to exit code 3.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <future>
#include <thread>

#include "daemon/api_server.hpp"
#include "daemon/json_rpc.hpp"
#include "tests/daemon/process.hpp"
#include "tools/palpactl/rpc_client.hpp"

namespace palpa::daemon {
namespace {

using nlohmann::json;
using palpactl::RpcClient;
using palpactl::RpcFailure;

class DaemonRpcClient : public ::testing::Test {
 protected:
  void SetUp() override {
    methods_.register_method(
        "echo", [](const json& params, const CallContext&) -> RpcResult { return params; });
    // Sends two notifications on the caller's connection before answering, like `subscribe`
    // followed by progress events.
    methods_.register_method("chatty", [this](const json&, const CallContext& ctx) -> RpcResult {
      subscriber_ = ctx.peer;
      ctx.peer->notify("progress", json{{"phase", "contact"}, {"fraction", 0.5}});
      ctx.peer->notify("progress", json{{"phase", "contact"}, {"fraction", 1.0}});
      return json("subscribed");
    });
    methods_.register_method("refuse", [](const json&, const CallContext&) -> RpcResult {
      return fail(operation_failed("no exploration running"));
    });
    ApiConfig config;
    config.socket = dir_ / "api.sock";
    server_ = std::make_unique<ApiServer>(io_, config, methods_);
    ASSERT_TRUE(server_->listen().ok());
    server_->on_disconnect([this](std::uint64_t) { ++disconnects_; });
    thread_ = std::thread([this] { io_.run(); });
  }

  void TearDown() override {
    asio::post(io_, [this] { server_->stop(); });
    thread_.join();
  }

  test::TempDir dir_;
  asio::io_context io_;
  MethodRegistry methods_;
  std::unique_ptr<ApiServer> server_;
  std::thread thread_;
  std::shared_ptr<RpcPeer> subscriber_;
  std::atomic<int> disconnects_{0};
};

TEST_F(DaemonRpcClient, CallsAndGetsResults) {
  auto client = RpcClient::connect((dir_ / "api.sock").string());
  ASSERT_TRUE(client.ok()) << client.error().message;
  auto r = client->call("echo", json{{"a", 1}});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(*r, (json{{"a", 1}}));
  r = client->call("echo", json::array({1, 2}));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, json::array({1, 2}));
}

TEST_F(DaemonRpcClient, ErrorsComeBackWithTheirCode) {
  auto client = RpcClient::connect((dir_ / "api.sock").string());
  ASSERT_TRUE(client.ok());
  auto r = client->call("refuse");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, RpcFailure::Kind::kRpc);
  EXPECT_EQ(r.error().code, kOperationFailed);
  EXPECT_EQ(r.error().message, "no exploration running");
  EXPECT_EQ(palpactl::exit_code_for(r.error()), 1);
  r = client->call("nope");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, kMethodNotFound);
}

TEST_F(DaemonRpcClient, NotificationsAreQueuedOrHandedToTheHandler) {
  auto client = RpcClient::connect((dir_ / "api.sock").string());
  ASSERT_TRUE(client.ok());
  auto r = client->call("chatty");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, "subscribed");
  auto n = client->next_notification(std::chrono::seconds(10));
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(n->method, "progress");
  EXPECT_EQ(n->params["fraction"], 0.5);
  n = client->next_notification(std::chrono::seconds(10));
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(n->params["fraction"], 1.0);
  // Later notifications on the kept peer reach the client too, through the handler during a call.
  std::vector<palpactl::Notification> got;
  client->on_notification([&got](const palpactl::Notification& note) { got.push_back(note); });
  asio::post(io_, [this] { subscriber_->notify("phase", json{{"phase", "rotate"}}); });
  n = client->next_notification(std::chrono::seconds(10));
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(n->method, "phase");
  asio::post(io_, [this] { subscriber_->notify("phase", json{{"phase", "squeeze"}}); });
  // The notification is written before the answer, so the call sees it first.
  asio::post(io_, [] {});
  r = client->call("echo", json{{"x", 1}});
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].params["phase"], "squeeze");
}

TEST_F(DaemonRpcClient, APeerKnowsWhenItsClientIsGone) {
  {
    auto client = RpcClient::connect((dir_ / "api.sock").string());
    ASSERT_TRUE(client.ok());
    ASSERT_TRUE(client->call("chatty").ok());
  }
  for (int i = 0; i < 1000 && disconnects_ == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(disconnects_, 1);
  std::promise<std::pair<bool, bool>> done;
  asio::post(io_, [&] {
    done.set_value({subscriber_->connected(), subscriber_->notify("late", json::object())});
  });
  const auto [connected, sent] = done.get_future().get();
  EXPECT_FALSE(connected);
  EXPECT_FALSE(sent);
}

TEST_F(DaemonRpcClient, NoDaemonIsUnreachableAndNamesTheSocket) {
  const std::string path = (dir_ / "other.sock").string();
  auto client = RpcClient::connect(path);
  ASSERT_FALSE(client.ok());
  EXPECT_EQ(client.error().kind, RpcFailure::Kind::kUnreachable);
  EXPECT_EQ(client.error().message,
            "cannot reach palpad at " + path + ": No such file or directory");
  EXPECT_EQ(palpactl::exit_code_for(client.error()), 3);
}

}  // namespace
}  // namespace palpa::daemon
