// The socket's own thread (daemon/api_server.hpp): the methods run on the io thread the server was
// given, the socket — reads, the writes of answers, the clients' closing — on the server's thread,
// at normal priority. So an answer of megabytes is written while the io thread is busy, a client
// that does not read holds no one up, and a line sent before hanging up is still handled.
#include <gtest/gtest.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <optional>
#include <string>
#include <thread>

#include "daemon/api_server.hpp"
#include "daemon/json_rpc.hpp"
#include "tests/daemon/process.hpp"

namespace palpa::daemon {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

constexpr std::size_t kBigAnswer = 4 << 20;  // far more than a socket buffer: the write waits

// A client on a plain blocking socket: a line out, lines in.
class Client {
 public:
  explicit Client(const std::filesystem::path& socket) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, socket.c_str(), sizeof a.sun_path - 1);
    EXPECT_EQ(::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << socket;
  }
  ~Client() { close(); }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;
  void close() {
    if (fd_ >= 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  void call(int id, const std::string& method) {
    const std::string line = json{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}}.dump() + "\n";
    ASSERT_EQ(::send(fd_, line.data(), line.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(line.size()));
  }
  // The next whole line, or nothing if none is complete within `timeout`.
  std::optional<json> answer(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (const auto nl = in_.find('\n'); nl != std::string::npos) {
        json j = json::parse(in_.substr(0, nl));
        in_.erase(0, nl + 1);
        return j;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now());
      pollfd p{fd_, POLLIN, 0};
      if (left.count() <= 0 || ::poll(&p, 1, static_cast<int>(left.count())) <= 0) {
        return std::nullopt;
      }
      char buf[65536];
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n <= 0) {
        return std::nullopt;
      }
      in_.append(buf, static_cast<std::size_t>(n));
    }
  }

 private:
  int fd_ = -1;
  std::string in_;
};

bool is_big(const std::optional<json>& a) {
  return a && a->contains("result") && (*a)["result"].is_string() &&
         (*a)["result"].get_ref<const std::string&>().size() == kBigAnswer;
}

class ApiSocketThread : public ::testing::Test {
 protected:
  void SetUp() override {
    methods_.register_method("big", [](const json&, const CallContext&) -> RpcResult {
      return json(std::string(kBigAnswer, 'x'));
    });
    methods_.register_method(
        "small", [](const json&, const CallContext&) -> RpcResult { return json("ok"); });
    methods_.register_method("on_io_thread", [this](const json&, const CallContext&) -> RpcResult {
      return json(std::this_thread::get_id() == io_thread_.load());
    });
    methods_.register_method("count", [this](const json&, const CallContext&) -> RpcResult {
      ++counted_;
      return json(counted_.load());
    });
  }
  void start() {
    ApiConfig config;
    config.socket = dir_.path() / "api.sock";
    config.client_write_buffer_bytes = 2 * kBigAnswer;
    server_ = std::make_unique<ApiServer>(io_, config, methods_);
    server_->on_disconnect([this](std::uint64_t) {
      disconnects_on_io_thread_ += std::this_thread::get_id() == io_thread_.load() ? 1 : 0;
      ++disconnects_;
    });
    ASSERT_TRUE(server_->listen().ok());
    thread_ = std::thread([this] {
      io_thread_ = std::this_thread::get_id();
      io_.run();
    });
  }
  void TearDown() override {
    if (thread_.joinable()) {
      asio::post(io_, [this] { server_->stop(); });
      thread_.join();
    }
  }
  std::filesystem::path socket() const { return dir_.path() / "api.sock"; }
  // Holds the io thread for `how_long`; `held` is true meanwhile.
  void hold_io_thread(std::chrono::milliseconds how_long) {
    std::promise<void> started;
    auto running = started.get_future();
    asio::post(io_, [this, how_long, &started] {
      held_ = true;
      started.set_value();
      std::this_thread::sleep_for(how_long);
      held_ = false;
    });
    running.wait();
  }

  test::TempDir dir_;
  asio::io_context io_;
  MethodRegistry methods_;
  std::unique_ptr<ApiServer> server_;
  std::thread thread_;
  std::atomic<std::thread::id> io_thread_;
  std::atomic<int> counted_{0};
  std::atomic<int> disconnects_{0};
  std::atomic<int> disconnects_on_io_thread_{0};
  std::atomic<bool> held_{false};
};

TEST_F(ApiSocketThread, MethodsRunOnTheIoThread) {
  start();
  Client c(socket());
  c.call(1, "on_io_thread");
  const auto a = c.answer(5s);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ((*a)["result"], true);
}

// The io thread made the answer and is then held: the socket thread writes it all meanwhile. With
// the writes on the io thread, nothing past the first socket buffer would come until it is free.
TEST_F(ApiSocketThread, AnAnswerOfMegabytesIsWrittenWhileTheIoThreadIsHeld) {
  start();
  Client c(socket());
  c.call(1, "big");
  std::this_thread::sleep_for(200ms);  // the answer is made and handed to the socket thread
  hold_io_thread(2s);
  EXPECT_TRUE(is_big(c.answer(10s)));
  EXPECT_TRUE(held_.load()) << "the answer came only once the io thread was free";
}

TEST_F(ApiSocketThread, AClientThatDoesNotReadHoldsNoOneUp) {
  start();
  Client a(socket());
  Client b(socket());
  a.call(1, "big");  // a reads nothing yet: its answer fills the socket and waits
  std::this_thread::sleep_for(100ms);
  b.call(2, "big");
  b.call(3, "small");
  EXPECT_TRUE(is_big(b.answer(10s)));
  const auto small = b.answer(5s);
  ASSERT_TRUE(small.has_value());
  EXPECT_EQ((*small)["result"], "ok");
  EXPECT_TRUE(is_big(a.answer(10s)));
}

// palpactl's Ctrl-C sends `abort` and hangs up at once: the line is handled all the same, and the
// client's going is told on the io thread.
TEST_F(ApiSocketThread, ALineSentBeforeHangingUpIsHandled) {
  start();
  {
    Client c(socket());
    c.call(1, "count");
  }
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while ((counted_ == 0 || disconnects_ == 0) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(counted_.load(), 1);
  EXPECT_EQ(disconnects_.load(), 1);
  EXPECT_EQ(disconnects_on_io_thread_.load(), 1);
  EXPECT_EQ(server_->client_count(), 0U);
}

// The notifications a method sends after its client went are dropped, and say so.
TEST_F(ApiSocketThread, APeerKeptPastItsClientSaysItIsGone) {
  std::shared_ptr<RpcPeer> kept;
  methods_.register_method("keep", [&kept](const json&, const CallContext& ctx) -> RpcResult {
    kept = ctx.peer;
    return json(true);
  });
  start();
  {
    Client c(socket());
    c.call(1, "keep");
    ASSERT_TRUE(c.answer(5s).has_value());
  }
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (disconnects_ == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  std::promise<std::pair<bool, bool>> done;
  asio::post(io_, [&] { done.set_value({kept->connected(), kept->notify("late", json{})}); });
  const auto [connected, notified] = done.get_future().get();
  EXPECT_FALSE(connected);
  EXPECT_FALSE(notified);
}

// Started by a SCHED_FIFO thread (palpad's io thread with realtime.priority), the socket thread
// runs at normal priority: its copies never hold a core from the cycle.
TEST_F(ApiSocketThread, TheSocketThreadLeavesRealTime) {
  sched_param fifo{};
  fifo.sched_priority = 1;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo) != 0) {
    GTEST_SKIP() << "SCHED_FIFO not permitted here (needs CAP_SYS_NICE or an rtprio limit)";
  }
  start();
  sched_param normal{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  Client c(socket());  // answered: the socket thread runs, past its first lines
  c.call(1, "small");
  ASSERT_TRUE(c.answer(5s).has_value());
  std::optional<int> policy;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream comm(task.path() / "comm");
    std::string name;
    std::getline(comm, name);
    if (name == "palpad-socket") {
      policy = sched_getscheduler(static_cast<pid_t>(std::stol(task.path().filename().string())));
    }
  }
  ASSERT_TRUE(policy.has_value()) << "no thread named palpad-socket";
  EXPECT_EQ(*policy, SCHED_OTHER);
}

}  // namespace
}  // namespace palpa::daemon
