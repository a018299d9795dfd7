// The socket's roles, reserved abort slot and bounds (issue 16 items 4 and 5), against palpad as a
// process with real credentials: the observer is a forked client that setuid()s to `nobody`
// before it connects, so SO_PEERCRED says what a real unprivileged user's would. Needs root (the
// test skips itself otherwise).
#include <gtest/gtest.h>

#include <grp.h>
#include <pwd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <csignal>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"

namespace palpa::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr uid_t kNobody = 65534;

std::string request(int id, const std::string& method, const std::string& params = "") {
  return R"({"jsonrpc":"2.0","id":)" + std::to_string(id) + R"(,"method":")" + method + "\"" +
         (params.empty() ? "" : ",\"params\":" + params) + "}\n";
}

json parse(const std::optional<std::string>& line) {
  return line ? json::parse(*line, nullptr, false) : json("no line");
}

// palpad on the test configuration; its socket is open to everyone (mode 0666 in a folder anyone
// may enter), so that `nobody` can connect and the roles, not the file mode, decide.
class Daemon {
 public:
  explicit Daemon(const std::string& api_lines) {
    ::chmod(dir_.path().c_str(), 0755);
    write_file(dir_ / "palpad.yaml", test_config(socket(), "  mode: \"0666\"\n" + api_lines));
    ChildOptions options;
    options.stderr_file = dir_ / "palpad.log";
    child_ = std::make_unique<Child>(std::vector<std::string>{palpad_binary().string(), "--config",
                                                              (dir_ / "palpad.yaml").string()},
                                     options);
    const auto end = std::chrono::steady_clock::now() + 60s;
    while (std::chrono::steady_clock::now() < end && !ready_) {
      LineClient probe(socket());
      ready_ = probe.connected() && probe.send(request(0, "version")) &&
               parse(probe.read_line(5s)).contains("result");
      if (!ready_) {
        std::this_thread::sleep_for(50ms);
      }
    }
  }
  ~Daemon() {
    child_->signal(SIGTERM);
    child_->wait(30s);
  }
  bool ready() const { return ready_; }
  fs::path socket() const { return dir_ / "palpad.sock"; }
  std::string log() const { return read_file(dir_ / "palpad.log"); }

 private:
  TempDir dir_;
  std::unique_ptr<Child> child_;
  bool ready_ = false;
};

// Connects as `nobody` (a forked child drops root first), sends `lines` one at a time and returns
// one answer line for each ("" when none came).
// `groups`: the child's supplementary groups (none by default).
std::vector<std::string> as_nobody(const fs::path& socket, const std::vector<std::string>& lines,
                                   const std::vector<gid_t>& groups = {}) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) {
    return {};
  }
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(pipe_fds[0]);
    if (::setgroups(groups.size(), groups.data()) != 0 || ::setgid(kNobody) != 0 ||
        ::setuid(kNobody) != 0) {
      ::_exit(2);
    }
    {
      LineClient c(socket);
      for (const auto& line : lines) {
        std::string answer;
        if (c.connected() && c.send(line)) {
          answer = c.read_line(20s).value_or("");
        }
        answer.push_back('\n');
        if (::write(pipe_fds[1], answer.data(), answer.size()) < 0) {
          ::_exit(3);
        }
      }
    }
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  std::string all;
  char buf[4096];
  ssize_t n = 0;
  while ((n = ::read(pipe_fds[0], buf, sizeof buf)) > 0) {
    all.append(buf, static_cast<std::size_t>(n));
  }
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the nobody client failed";
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t nl = all.find('\n'); nl != std::string::npos; nl = all.find('\n', start)) {
    out.push_back(all.substr(start, nl - start));
    start = nl + 1;
  }
  return out;
}

class DaemonSocketRoles : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) {
      GTEST_SKIP() << "needs root, to connect as nobody";
    }
  }
};

TEST_F(DaemonSocketRoles, AnObserverReadsButMayNotMoveTheRobot) {
  Daemon d("");
  ASSERT_TRUE(d.ready()) << d.log();
  const auto answers =
      as_nobody(d.socket(), {request(1, "version"), request(2, "status"), request(3, "runs"),
                             request(4, "explore", R"({"label":"x"})"), request(5, "calibrate_pad"),
                             request(6, "ack_fault"), request(7, "abort")});
  ASSERT_EQ(answers.size(), 7u);
  const json version = json::parse(answers[0], nullptr, false);
  EXPECT_EQ(version["result"]["role"], "observer") << answers[0];
  EXPECT_EQ(version["result"]["role_methods"],
            json({"export", "recognize", "run", "runs", "status", "subscribe", "version"}))
      << answers[0];
  EXPECT_TRUE(json::parse(answers[1], nullptr, false).contains("result")) << answers[1];
  EXPECT_TRUE(json::parse(answers[2], nullptr, false).contains("result")) << answers[2];
  const json explore = json::parse(answers[3], nullptr, false);
  EXPECT_EQ(explore["error"]["code"], -32002) << answers[3];
  EXPECT_EQ(explore["error"]["message"],
            "explore needs the operator role (api.operator_group is not set: only root and "
            "palpad's own user are operators)");
  EXPECT_EQ(explore["error"]["data"], json({{"role", "observer"}, {"needs", "operator"}}));
  for (std::size_t i : {4u, 5u}) {
    EXPECT_EQ(json::parse(answers[i], nullptr, false)["error"]["code"], -32002) << answers[i];
  }
  // abort: an observer that did not start the run is refused too, and told why.
  const json abort = json::parse(answers[6], nullptr, false);
  EXPECT_EQ(abort["error"]["message"],
            "abort needs the operator role or to be the client that started the run "
            "(api.operator_group is not set: only root and palpad's own user are operators)")
      << answers[6];
  // Root is an operator: its explore gets past the role (and, not waiting for the cell, is refused
  // for the missing robot).
  LineClient root(d.socket());
  ASSERT_TRUE(root.send(request(8, "explore", R"({"label":"x","wait":false})")));
  const json r = parse(root.read_line());
  EXPECT_EQ(r["error"]["code"], -32001) << r.dump();
}

TEST_F(DaemonSocketRoles, TheOperatorGroupMakesItsMembersOperators) {
  // nobody's primary group is nogroup (65534): as the operator group, it makes nobody an operator.
  const group* g = ::getgrgid(kNobody);
  ASSERT_NE(g, nullptr);
  const std::string name = g->gr_name;
  Daemon d("  operator_group: " + name + "\n");
  ASSERT_TRUE(d.ready()) << d.log();
  const auto answers = as_nobody(
      d.socket(), {request(1, "version"), request(2, "explore", R"({"label":"x","wait":false})")});
  ASSERT_EQ(answers.size(), 2u);
  EXPECT_EQ(json::parse(answers[0], nullptr, false)["result"]["role"], "operator") << answers[0];
  EXPECT_EQ(json::parse(answers[1], nullptr, false)["error"]["code"], -32001) << answers[1];
}

// A supplementary group counts as the process has it (SO_PEERGROUPS), not as the group database
// lists it: nobody is no member of `daemon` in /etc/group, but this client process has it.
TEST_F(DaemonSocketRoles, ASupplementaryGroupOfTheProcessMakesItAnOperator) {
  const group* g = ::getgrnam("daemon");
  if (g == nullptr) {
    GTEST_SKIP() << "no group daemon on this machine";
  }
  const gid_t daemon_gid = g->gr_gid;
  Daemon d("  operator_group: daemon\n");
  ASSERT_TRUE(d.ready()) << d.log();
  const auto without = as_nobody(d.socket(), {request(1, "version")});
  ASSERT_EQ(without.size(), 1u);
  EXPECT_EQ(json::parse(without[0], nullptr, false)["result"]["role"], "observer") << without[0];
  const auto with = as_nobody(d.socket(), {request(1, "version")}, {daemon_gid});
  ASSERT_EQ(with.size(), 1u);
  EXPECT_EQ(json::parse(with[0], nullptr, false)["result"]["role"], "operator") << with[0];
}

TEST_F(DaemonSocketRoles, AnUnknownOperatorGroupStopsTheStart) {
  TempDir dir;
  write_file(dir / "palpad.yaml",
             test_config(dir / "palpad.sock", "  operator_group: no-such-group-palpa\n"));
  const auto r =
      run({palpad_binary().string(), "--config", (dir / "palpad.yaml").string()}, {}, 60s);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("api.operator_group: no such group \"no-such-group-palpa\""),
            std::string::npos)
      << r.err;
}

TEST_F(DaemonSocketRoles, OneSlotAboveTheLimitIsKeptForAbort) {
  Daemon d("  max_clients: 2\n");
  ASSERT_TRUE(d.ready()) << d.log();
  LineClient a(d.socket());
  LineClient b(d.socket());
  ASSERT_TRUE(a.send(request(1, "version")));
  ASSERT_TRUE(b.send(request(2, "version")));
  ASSERT_EQ(parse(a.read_line())["id"], 1);
  ASSERT_EQ(parse(b.read_line())["id"], 2);
  // The third gets the slot kept for abort: abort is admitted (no run here: "no exploration is
  // running" is the abort's own answer), then the connection is closed.
  LineClient slot(d.socket());
  ASSERT_TRUE(slot.send(request(3, "abort")));
  const json aborted = parse(slot.read_line());
  EXPECT_EQ(aborted["error"]["message"], "abort: no exploration is running") << aborted.dump();
  EXPECT_TRUE(slot.closed_by_server());
  // In the slot, only abort, status and version.
  LineClient other(d.socket());
  ASSERT_TRUE(other.send(request(4, "runs")));
  const json refused = parse(other.read_line());
  EXPECT_EQ(refused["error"]["code"], -32002) << refused.dump();
  EXPECT_EQ(refused["error"]["message"],
            "runs: this connection is in the slot kept for abort (api.max_clients clients are "
            "connected); it may call only abort, status, version");
  EXPECT_TRUE(other.closed_by_server());
  // While the slot is taken, one more is refused as before.
  LineClient holder(d.socket());
  ASSERT_TRUE(holder.connected());
  // Connections are accepted in the order they were made: the holder has the slot.
  LineClient refused_client(d.socket());
  const json busy = parse(refused_client.read_line());
  EXPECT_EQ(busy["error"]["code"], -32000) << busy.dump();
  // The slot's holder that says nothing is closed after a few seconds.
  EXPECT_TRUE(holder.closed_by_server(20s));
}

TEST_F(DaemonSocketRoles, ABatchIsBoundedInCount) {
  Daemon d("  max_batch: 3\n");
  ASSERT_TRUE(d.ready()) << d.log();
  LineClient c(d.socket());
  const std::string call = R"({"jsonrpc":"2.0","id":1,"method":"version"})";
  const std::string batch = "[" + call + "," + call + "," + call + "," + call + "]\n";
  ASSERT_TRUE(c.send(batch));
  const json e = parse(c.read_line());
  EXPECT_EQ(e["error"]["code"], -32600) << e.dump();
  EXPECT_EQ(e["error"]["message"], "invalid request: a batch of 4 calls; api.max_batch is 3");
  // (The answer bound is tested on the registry, json_rpc_test.cpp: no answer of a palpad without
  // runs is reliably over the smallest bound.)
  // The connection stays usable.
  ASSERT_TRUE(c.send(request(10, "version")));
  EXPECT_EQ(parse(c.read_line())["id"], 10);
}

TEST_F(DaemonSocketRoles, AnIdleClientIsClosedButASubscriberIsNot) {
  Daemon d("  idle_timeout_s: 1\n");
  ASSERT_TRUE(d.ready()) << d.log();
  LineClient idle(d.socket());
  LineClient subscriber(d.socket());
  ASSERT_TRUE(idle.send(request(1, "version")));
  ASSERT_EQ(parse(idle.read_line())["id"], 1);
  ASSERT_TRUE(subscriber.send(request(2, "subscribe")));
  ASSERT_EQ(parse(subscriber.read_line())["id"], 2);
  EXPECT_TRUE(idle.closed_by_server(20s));
  // The subscriber, silent as long, is still served.
  ASSERT_TRUE(subscriber.send(request(3, "version")));
  EXPECT_EQ(parse(subscriber.read_line())["id"], 3);
}

}  // namespace
}  // namespace palpa::test
