// palpad as a process: its command line, READY/STATUS/WATCHDOG/STOPPING on a private NOTIFY_SOCKET,
// the socket API with every kind of bad input, 100 clients at once, SIGHUP, SIGTERM with clients
// connected, socket activation, and palpactl status against it.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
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

constexpr auto kStartTimeout = 60s;  // the ASan build on a loaded machine

// One palpad with its own folder, configuration, socket and notification socket.
class Palpad {
 public:
  explicit Palpad(const std::string& api_lines = "", std::map<std::string, std::string> env = {},
                  int listen_fd = -1, const std::string& extra = "")
      : notify_(dir_ / "notify") {
    write_file(config(), test_config(socket(), api_lines, extra));
    ChildOptions options;
    options.env = std::move(env);
    options.env["NOTIFY_SOCKET"] = notify_.path().string();
    options.stderr_file = log_path();
    options.listen_fd = listen_fd;
    child_ = std::make_unique<Child>(
        std::vector<std::string>{palpad_binary().string(), "--config", config().string()}, options);
  }

  // Waits for READY=1; the datagrams seen on the way are kept.
  bool ready() {
    const auto m = notify_.wait_for("READY=1", kStartTimeout, &seen_);
    return m.has_value();
  }

  fs::path socket() const { return dir_ / "palpad.sock"; }
  fs::path config() const { return dir_ / "palpad.yaml"; }
  fs::path log_path() const { return dir_ / "palpad.log"; }
  std::string log() const { return read_file(log_path()); }
  const fs::path& dir() const { return dir_.path(); }
  NotifyListener& notify() { return notify_; }
  std::vector<std::string>& seen() { return seen_; }
  Child& child() { return *child_; }

  // SIGTERM, then the exit code.
  std::optional<int> stop() {
    child_->signal(SIGTERM);
    return child_->wait(30s);
  }

 private:
  TempDir dir_;
  NotifyListener notify_;
  std::vector<std::string> seen_;
  std::unique_ptr<Child> child_;
};

json read_json(LineClient& c) {
  const auto line = c.read_line();
  if (!line) {
    return json("no line");
  }
  return json::parse(*line, nullptr, false);
}

std::string request(int id, const std::string& method, const std::string& params = "") {
  return R"({"jsonrpc":"2.0","id":)" + std::to_string(id) + R"(,"method":")" + method + "\"" +
         (params.empty() ? "" : ",\"params\":" + params) + "}\n";
}

TEST(DaemonPalpad, PrintsItsVersion) {
  const auto r = run({palpad_binary().string(), "--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, std::string("palpad ") + PALPA_VERSION + "\n");
}

TEST(DaemonPalpad, ChecksAConfiguration) {
  TempDir dir;
  write_file(dir / "good.yaml", test_config(dir / "s.sock"));
  write_file(dir / "bad.yaml", test_config(dir / "s.sock", "", "fri:\n  send_period_ms: 0\n"));
  auto r = run({palpad_binary().string(), "--check-config", (dir / "good.yaml").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // A second fri section is a duplicate key; the message names it and its line.
  r = run({palpad_binary().string(), "--check-config", (dir / "bad.yaml").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "palpad: " + (dir / "bad.yaml").string() + ": fri: duplicate key (line 14)\n");
  write_file(dir / "range.yaml", "fri:\n  send_period_ms: 0\ngripper: {host: h}\nfingers: []\n");
  r = run({palpad_binary().string(), "--check-config", (dir / "range.yaml").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "palpad: " + (dir / "range.yaml").string() +
                       ": fri.send_period_ms: must be 1..100, got 0\n");
  write_file(dir / "syntax.yaml", "fri: {send_period_ms: 5\n");
  r = run({palpad_binary().string(), "--check-config", (dir / "syntax.yaml").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(": line 2, column 1: YAML syntax error: "), std::string::npos) << r.err;
  for (const char* shipped : {"palpad.yaml", "sim.yaml"}) {
    r = run({palpad_binary().string(), "--check-config",
             std::string(PALPA_SOURCE_DIR) + "/config/" + shipped});
    EXPECT_EQ(r.exit_code, 0) << shipped << ": " << r.err;
  }
  r = run({palpad_binary().string(), "--bogus"});
  EXPECT_EQ(r.exit_code, 2);
}

TEST(DaemonPalpad, RefusesToRunWithABrokenConfiguration) {
  TempDir dir;
  write_file(dir / "bad.yaml", test_config(dir / "s.sock", "", "limits:\n  max_torque: 0\n"));
  const auto r = run({palpad_binary().string(), "--config", (dir / "bad.yaml").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("limits.max_torque: must be 0.01..20, got 0"), std::string::npos) << r.err;
}

TEST(DaemonPalpad, NotifiesReadyStatusWatchdogAndStopping) {
  Palpad d("", {{"WATCHDOG_USEC", "200000"}});
  ASSERT_TRUE(d.ready()) << d.log();
  const std::string& ready = d.seen().back();
  EXPECT_NE(ready.find("STATUS=listening on " + d.socket().string()), std::string::npos) << ready;
  // The socket is there once READY is sent, with the configured mode.
  struct stat st {};
  ASSERT_EQ(::lstat(d.socket().c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0660u);
  // Pings at half the interval, from the loop, while it is healthy.
  EXPECT_TRUE(d.notify().wait_for("WATCHDOG=1", 30s));
  EXPECT_TRUE(d.notify().wait_for("WATCHDOG=1", 30s));
  d.child().signal(SIGTERM);
  const auto stopping = d.notify().wait_for("STOPPING=1", 30s);
  ASSERT_TRUE(stopping);
  EXPECT_NE(stopping->find("STATUS=stopping (SIGTERM)"), std::string::npos);
  EXPECT_EQ(d.child().wait(30s), 0);
  EXPECT_FALSE(fs::exists(d.socket())) << "the socket file is removed at exit";
  const std::string log = d.log();
  EXPECT_NE(log.find("config fri: {"), std::string::npos)
      << "the effective configuration is logged";
  EXPECT_NE(log.find("palpad stopped"), std::string::npos);
}

TEST(DaemonPalpad, NoWatchdogPingsUnlessAsked) {
  Palpad d;
  ASSERT_TRUE(d.ready()) << d.log();
  LineClient c(d.socket());
  ASSERT_TRUE(c.send(request(1, "status")));
  const json s = read_json(c);
  EXPECT_EQ(s["result"]["daemon"]["systemd"]["watchdog_interval"], 0.0);
  EXPECT_EQ(s["result"]["daemon"]["systemd"]["notify"], true);
  EXPECT_EQ(d.stop(), 0);
  for (const auto& m : d.seen()) {
    EXPECT_EQ(m.find("WATCHDOG=1"), std::string::npos);
  }
}

TEST(DaemonPalpad, AnswersStatusAndVersion) {
  Palpad d;
  ASSERT_TRUE(d.ready()) << d.log();
  LineClient c(d.socket());
  ASSERT_TRUE(c.connected());
  ASSERT_TRUE(c.send(request(1, "version")));
  const json v = read_json(c);
  EXPECT_EQ(v["id"], 1);
  EXPECT_EQ(v["result"]["name"], "palpad");
  EXPECT_EQ(v["result"]["version"], PALPA_VERSION);
  // Later work registers more methods; these two are there from the start.
  const json& methods = v["result"]["methods"];
  EXPECT_NE(std::find(methods.begin(), methods.end(), "status"), methods.end()) << methods.dump();
  EXPECT_NE(std::find(methods.begin(), methods.end(), "version"), methods.end()) << methods.dump();
  ASSERT_TRUE(c.send(request(2, "status")));
  const json s = read_json(c);
  EXPECT_EQ(s["id"], 2);
  EXPECT_EQ(s["result"]["daemon"]["version"], PALPA_VERSION);
  EXPECT_EQ(s["result"]["daemon"]["pid"], d.child().pid());
  EXPECT_EQ(s["result"]["daemon"]["socket"], d.socket().string());
  EXPECT_EQ(s["result"]["daemon"]["config"], d.config().string());
  EXPECT_EQ(s["result"]["daemon"]["clients"], 1);
  EXPECT_EQ(s["result"]["daemon"]["realtime"]["sched_fifo"]["requested"], false);
  EXPECT_EQ(s["result"]["phase"], "idle");
  EXPECT_TRUE(s["result"]["devices"].is_object());
  EXPECT_EQ(d.stop(), 0);
  // SO_PEERCRED: the client's pid (ours) is logged with its connection.
  EXPECT_NE(d.log().find("connected: pid " + std::to_string(::getpid()) + " uid " +
                         std::to_string(::getuid())),
            std::string::npos)
      << d.log();
}

TEST(DaemonPalpad, BadInputGetsAnErrorAndTheConnectionStaysUsable) {
  Palpad d;
  ASSERT_TRUE(d.ready()) << d.log();
  LineClient c(d.socket());
  struct Case {
    std::string line;
    int code;
  };
  const std::vector<Case> cases{
      {"{\"jsonrpc\":\"2.0\",\"id\":1,\"method\":\n", -32700},     // malformed JSON
      {"not json at all\n", -32700},                               // not JSON
      {"{\"jsonrpc\":\"2.0\",\"id\":2,\"method\":17}\n", -32600},  // wrong type: method
      {"{\"jsonrpc\":\"2.0\",\"id\":3,\"method\":\"status\",\"params\":5}\n",
       -32600},                                                            // wrong type: params
      {"{\"id\":4,\"method\":\"status\"}\n", -32600},                      // no jsonrpc member
      {"[]\n", -32600},                                                    // empty batch
      {"{\"jsonrpc\":\"2.0\",\"id\":5,\"method\":\"launch\"}\n", -32601},  // unknown method
      {"{\"jsonrpc\":\"2.0\",\"id\":6,\"method\":\"version\",\"params\":{\"x\":1}}\n",
       -32602},  // bad params
  };
  for (const auto& bad : cases) {
    SCOPED_TRACE(bad.line);
    ASSERT_TRUE(c.send(bad.line));
    const json e = read_json(c);
    EXPECT_EQ(e["error"]["code"], bad.code) << e.dump();
    // ... and the same connection still answers.
    ASSERT_TRUE(c.send(request(100, "version")));
    EXPECT_EQ(read_json(c)["result"]["name"], "palpad");
  }
  // A notification to an unknown method gets no answer at all: the next line is the next answer.
  ASSERT_TRUE(c.send("{\"jsonrpc\":\"2.0\",\"method\":\"launch\"}\n" + request(101, "version")));
  EXPECT_EQ(read_json(c)["id"], 101);
  // Requests split across writes and several in one write.
  const std::string two = request(102, "version") + request(103, "version");
  ASSERT_TRUE(c.send(two.substr(0, 10)));
  ASSERT_TRUE(c.send(two.substr(10)));
  EXPECT_EQ(read_json(c)["id"], 102);
  EXPECT_EQ(read_json(c)["id"], 103);
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonPalpad, AnOverlongLineIsAnsweredAndTheConnectionClosed) {
  Palpad d("  max_line_bytes: 1024\n");
  ASSERT_TRUE(d.ready()) << d.log();
  LineClient c(d.socket());
  // Within the limit: fine, even when it arrives in pieces.
  ASSERT_TRUE(c.send(request(1, "version")));
  EXPECT_EQ(read_json(c)["id"], 1);
  // Over it, without a newline ever coming: answered as soon as the limit is passed, then closed.
  ASSERT_TRUE(c.send("{\"jsonrpc\":\"2.0\",\"id\":2,\"method\":\"status\",\"params\":{\"pad\":\"" +
                     std::string(4000, 'x')));
  const json e = read_json(c);
  EXPECT_EQ(e["error"]["code"], -32600);
  EXPECT_EQ(e["error"]["message"], "invalid request: line longer than 1024 bytes");
  EXPECT_TRUE(c.closed_by_server());
  // The daemon itself carries on.
  LineClient other(d.socket());
  ASSERT_TRUE(other.send(request(3, "version")));
  EXPECT_EQ(read_json(other)["id"], 3);
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonPalpad, AClientThatNeverReadsIsDroppedWithoutBlockingTheOthers) {
  Palpad d("  client_write_buffer_bytes: 4096\n");
  ASSERT_TRUE(d.ready()) << d.log();
  LineClient lazy(d.socket());
  LineClient busy(d.socket());
  // The lazy client asks for far more than the kernel's socket buffers and the 4 KiB limit hold,
  // and never reads. Its sends fail once the daemon has dropped it; that is expected.
  std::string burst;
  for (int i = 0; i < 200; ++i) {
    burst += request(i, "status");
  }
  for (int round = 0; round < 50; ++round) {
    if (!lazy.send(burst)) {
      break;
    }
    // Meanwhile the loop keeps answering others.
    ASSERT_TRUE(busy.send(request(round, "version")));
    ASSERT_EQ(read_json(busy)["id"], round);
  }
  EXPECT_TRUE(lazy.closed_by_server());
  ASSERT_TRUE(busy.send(request(999, "status")));
  const json s = read_json(busy);
  EXPECT_EQ(s["id"], 999);
  EXPECT_EQ(s["result"]["daemon"]["clients"], 1);
  EXPECT_EQ(d.stop(), 0);
  EXPECT_NE(d.log().find("does not read its answers"), std::string::npos) << d.log();
}

TEST(DaemonPalpad, ServesAHundredClientsAtOnce) {
  Palpad d;
  ASSERT_TRUE(d.ready()) << d.log();
  constexpr int kClients = 100;
  std::vector<std::unique_ptr<LineClient>> clients;
  for (int i = 0; i < kClients; ++i) {
    clients.push_back(std::make_unique<LineClient>(d.socket()));
    ASSERT_TRUE(clients.back()->connected()) << i;
  }
  // connect() returns once the kernel queued the connection; one answer each proves palpad has
  // accepted them all.
  for (int i = 0; i < kClients; ++i) {
    ASSERT_TRUE(clients[static_cast<std::size_t>(i)]->send(request(i, "version")));
    ASSERT_EQ(read_json(*clients[static_cast<std::size_t>(i)])["id"], i);
  }
  // Every client asks before any reads, so all 100 requests are in the daemon at once.
  for (int i = 0; i < kClients; ++i) {
    ASSERT_TRUE(clients[static_cast<std::size_t>(i)]->send(request(i, "status")));
  }
  for (int i = 0; i < kClients; ++i) {
    const json s = read_json(*clients[static_cast<std::size_t>(i)]);
    ASSERT_EQ(s["id"], i) << s.dump();
    EXPECT_EQ(s["result"]["daemon"]["clients"], kClients);
  }
  for (int round = 0; round < 3; ++round) {
    for (int i = 0; i < kClients; ++i) {
      ASSERT_TRUE(clients[static_cast<std::size_t>(i)]->send(request(1000 * round + i, "version")));
    }
    for (int i = 0; i < kClients; ++i) {
      ASSERT_EQ(read_json(*clients[static_cast<std::size_t>(i)])["id"], 1000 * round + i);
    }
  }
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonPalpad, RefusesClientsBeyondTheLimit) {
  Palpad d("  max_clients: 2\n");
  ASSERT_TRUE(d.ready()) << d.log();
  LineClient a(d.socket());
  LineClient b(d.socket());
  ASSERT_TRUE(a.send(request(1, "version")));
  ASSERT_TRUE(b.send(request(2, "version")));
  EXPECT_EQ(read_json(a)["id"], 1);
  EXPECT_EQ(read_json(b)["id"], 2);
  // The third is admitted into the slot kept for abort (socket_roles_test.cpp); the fourth is not.
  LineClient third(d.socket());
  ASSERT_TRUE(third.connected());
  LineClient fourth(d.socket());
  const json e = read_json(fourth);
  EXPECT_EQ(e["error"]["code"], -32000);
  EXPECT_EQ(e["error"]["message"], "too many clients (api.max_clients is 2)");
  EXPECT_TRUE(fourth.closed_by_server());
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonPalpad, StopsCleanlyOnSigtermWithClientsConnected) {
  Palpad d;
  ASSERT_TRUE(d.ready()) << d.log();
  std::vector<std::unique_ptr<LineClient>> clients;
  for (int i = 0; i < 10; ++i) {
    clients.push_back(std::make_unique<LineClient>(d.socket()));
    ASSERT_TRUE(clients.back()->send(request(i, "version")));
    ASSERT_EQ(read_json(*clients.back())["id"], i);
  }
  // One is in the middle of a request, one has answers it has not read.
  ASSERT_TRUE(clients[0]->send("{\"jsonrpc\":\"2.0\",\"id\":"));
  ASSERT_TRUE(clients[1]->send(request(50, "status") + request(51, "status")));
  ASSERT_EQ(read_json(*clients[1])["id"], 50);
  d.child().signal(SIGTERM);
  EXPECT_EQ(d.child().wait(30s), 0);
  for (auto& c : clients) {
    EXPECT_TRUE(c->closed_by_server());
  }
  EXPECT_FALSE(fs::exists(d.socket()));
  const std::string log = d.log();
  EXPECT_NE(log.find("SIGTERM: stopping"), std::string::npos) << log;
  EXPECT_NE(log.find("closed 10 client connection(s)"), std::string::npos) << log;
  EXPECT_NE(log.find("palpad stopped"), std::string::npos) << log;
}

TEST(DaemonPalpad, SigintStopsItToo) {
  Palpad d;
  ASSERT_TRUE(d.ready()) << d.log();
  d.child().signal(SIGINT);
  EXPECT_EQ(d.child().wait(30s), 0);
  EXPECT_NE(d.log().find("SIGINT: stopping"), std::string::npos);
}

TEST(DaemonPalpad, SighupReloadsTheLogLevelAndKeepsABrokenFileOut) {
  Palpad d;
  ASSERT_TRUE(d.ready()) << d.log();
  write_file(d.config(),
             test_config(d.socket(), "", "logging:\n  level: debug\nlimits:\n  max_force: 20\n"));
  d.child().signal(SIGHUP);
  ASSERT_TRUE(d.notify().wait_for("READY=1", 30s));
  LineClient c(d.socket());
  ASSERT_TRUE(c.send(request(1, "status")));
  EXPECT_EQ(read_json(c)["result"]["daemon"]["log_level"], "debug");
  write_file(d.config(), test_config(d.socket(), "", "logging:\n  level: nonsense\n"));
  d.child().signal(SIGHUP);
  ASSERT_TRUE(d.notify().wait_for("READY=1", 30s));
  ASSERT_TRUE(c.send(request(2, "status")));
  EXPECT_EQ(read_json(c)["result"]["daemon"]["log_level"], "debug");
  EXPECT_EQ(d.stop(), 0);
  const std::string log = d.log();
  EXPECT_NE(log.find("SIGHUP: logging.level info -> debug"), std::string::npos) << log;
  EXPECT_NE(log.find("SIGHUP: changes in limits take effect after a restart"), std::string::npos)
      << log;
  EXPECT_NE(log.find("logging.level: must be one of"), std::string::npos) << log;
  EXPECT_NE(log.find("keeping the running configuration"), std::string::npos) << log;
}

TEST(DaemonPalpad, ReplacesAStaleSocketButNotALiveOne) {
  TempDir dir;
  const fs::path sock = dir / "palpad.sock";
  {
    // A socket file nobody listens on, as a crashed daemon leaves it.
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, sock.c_str(), sizeof addr.sun_path - 1);
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ::close(fd);
  }
  write_file(dir / "a.yaml", test_config(sock));
  NotifyListener notify(dir / "notify");
  ChildOptions options;
  options.env["NOTIFY_SOCKET"] = notify.path().string();
  options.stderr_file = dir / "a.log";
  Child first({palpad_binary().string(), "--config", (dir / "a.yaml").string()}, options);
  ASSERT_TRUE(notify.wait_for("READY=1", kStartTimeout)) << read_file(dir / "a.log");
  EXPECT_NE(read_file(dir / "a.log").find("removing stale socket"), std::string::npos);
  // A second daemon on the same path refuses to start and leaves the first one alone.
  const auto second = run({palpad_binary().string(), "--config", (dir / "a.yaml").string()});
  EXPECT_EQ(second.exit_code, 1);
  EXPECT_NE(second.err.find("another process is listening on it"), std::string::npos) << second.err;
  LineClient c(sock);
  ASSERT_TRUE(c.send(request(1, "version")));
  EXPECT_EQ(read_json(c)["id"], 1);
  first.signal(SIGTERM);
  EXPECT_EQ(first.wait(30s), 0);
}

TEST(DaemonPalpad, TakesTheSocketFromSystemd) {
  TempDir dir;
  const fs::path sock = dir / "activated.sock";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, sock.c_str(), sizeof addr.sun_path - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(fd, 16), 0);
  // The configured path is elsewhere: the passed socket wins.
  Palpad d("", {}, fd);
  ::close(fd);
  ASSERT_TRUE(d.ready()) << d.log();
  EXPECT_FALSE(fs::exists(d.socket()));
  LineClient c(sock);
  ASSERT_TRUE(c.send(request(1, "status")));
  const json s = read_json(c);
  EXPECT_EQ(s["result"]["daemon"]["socket_activated"], true);
  EXPECT_EQ(s["result"]["daemon"]["socket"], sock.string());
  EXPECT_EQ(d.stop(), 0);
  EXPECT_TRUE(fs::exists(sock)) << "a socket systemd owns stays";
}

TEST(DaemonPalpad, ReportsARefusedRealtimeSetupLoudlyAndRunsOn) {
  // An RLIMIT_RTPRIO of 0 and no CAP_SYS_NICE would refuse SCHED_FIFO; as root in a container it
  // may be granted. Either way the outcome is reported, never dropped.
  TempDir dir;
  write_file(dir / "rt.yaml", test_config(dir / "s.sock", "", "realtime:\n  priority: 10\n"));
  NotifyListener notify(dir / "notify");
  ChildOptions options;
  options.env["NOTIFY_SOCKET"] = notify.path().string();
  options.stderr_file = dir / "rt.log";
  Child child({palpad_binary().string(), "--config", (dir / "rt.yaml").string()}, options);
  ASSERT_TRUE(notify.wait_for("READY=1", kStartTimeout)) << read_file(dir / "rt.log");
  LineClient c(dir / "s.sock");
  ASSERT_TRUE(c.send(request(1, "status")));
  const json rt = read_json(c)["result"]["daemon"]["realtime"]["sched_fifo"];
  EXPECT_EQ(rt["requested"], true);
  const std::string log = read_file(dir / "rt.log");
  if (rt["ok"] == true) {
    EXPECT_NE(log.find("real-time: SCHED_FIFO priority 10"), std::string::npos) << log;
  } else {
    EXPECT_NE(log.find("[error] real-time: SCHED_FIFO priority 10 refused: "), std::string::npos)
        << log;
  }
  child.signal(SIGTERM);
  EXPECT_EQ(child.wait(30s), 0);
}

TEST(DaemonPalpad, LogsForJournaldWithPriorityPrefixes) {
  // JOURNAL_STREAM must name palpad's stderr; the log file stands in for journald's stream.
  TempDir dir;
  write_file(dir / "j.yaml", test_config(dir / "s.sock"));
  write_file(dir / "j.log", "");
  struct stat st {};
  ASSERT_EQ(::stat((dir / "j.log").c_str(), &st), 0);
  NotifyListener notify(dir / "notify");
  ChildOptions options;
  options.env["NOTIFY_SOCKET"] = notify.path().string();
  options.env["JOURNAL_STREAM"] = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  options.stderr_file = dir / "j.log";
  // Re-creating the file with O_TRUNC keeps its inode.
  Child child({palpad_binary().string(), "--config", (dir / "j.yaml").string()}, options);
  ASSERT_TRUE(notify.wait_for("READY=1", kStartTimeout)) << read_file(dir / "j.log");
  child.signal(SIGTERM);
  EXPECT_EQ(child.wait(30s), 0);
  const std::string log = read_file(dir / "j.log");
  EXPECT_EQ(log.rfind("<6>palpad ", 0), 0u) << log;
  EXPECT_NE(log.find("\n<6>palpad ready: listening on "), std::string::npos) << log;
  EXPECT_EQ(log.find("\x1b["), std::string::npos) << "no colour";
  EXPECT_EQ(log.find("[info]"), std::string::npos) << "no human prefix";
}

// palpactl status against the daemon, and without one.
TEST(DaemonPalpactl, StatusShowsTheDaemon) {
  Palpad d;
  ASSERT_TRUE(d.ready()) << d.log();
  auto r = run({palpactl_binary().string(), "--socket", d.socket().string(), "status"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(
      r.out.rfind(
          std::string("palpad ") + PALPA_VERSION + ", pid " + std::to_string(d.child().pid()), 0),
      0u)
      << r.out;
  EXPECT_NE(r.out.find("  socket      " + d.socket().string() + "\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nphase: idle\n"), std::string::npos) << r.out;
  r = run({palpactl_binary().string(), "status", "--json"},
          {{"PALPA_SOCKET", d.socket().string()}});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.out;
  EXPECT_EQ(j["daemon"]["version"], PALPA_VERSION);
  EXPECT_EQ(j["phase"], "idle");
  EXPECT_EQ(r.out.back(), '\n');
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << "one object, one line";
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonPalpactl, ExitsThreeWhenTheDaemonIsNotReachable) {
  TempDir dir;
  const std::string missing = (dir / "nobody.sock").string();
  auto r = run({palpactl_binary().string(), "--socket", missing, "status"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, "palpactl: cannot reach palpad at " + missing + ": No such file or directory\n");
  EXPECT_TRUE(r.out.empty());
  r = run({palpactl_binary().string(), "status", "--json"}, {{"PALPA_SOCKET", missing}});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find(missing), std::string::npos);
  r = run({palpactl_binary().string(), "status", "--no-such-option"});
  EXPECT_EQ(r.exit_code, 2);
}

// Every command that talks to palpad says the same when there is none, and exits 3.
TEST(DaemonPalpactl, EveryDaemonCommandExitsThreeWithoutADaemon) {
  TempDir dir;
  const std::string missing = (dir / "nobody.sock").string();
  const std::vector<std::vector<std::string>> commands = {
      {"status"}, {"runs"}, {"run", "1"}, {"export", "1"}, {"abort"}, {"ack-fault"}, {"explore"}};
  for (const auto& command : commands) {
    std::vector<std::string> argv = {palpactl_binary().string(), "--socket", missing};
    argv.insert(argv.end(), command.begin(), command.end());
    const auto r = run(argv);
    EXPECT_EQ(r.exit_code, 3) << command[0];
    EXPECT_EQ(r.err,
              "palpactl: cannot reach palpad at " + missing + ": No such file or directory\n")
        << command[0];
    EXPECT_TRUE(r.out.empty()) << command[0] << ": " << r.out;
  }
}

// The daemon's refusals come back on stderr naming the command, with exit code 1; stdout stays
// empty (a script reading `--json` gets nothing to misread).
TEST(DaemonPalpactl, TheDaemonsErrorsAreReportedWithTheCommand) {
  Palpad d;
  ASSERT_TRUE(d.ready()) << d.log();
  auto palpactl = [&d](std::vector<std::string> args) {
    args.insert(args.begin(), {palpactl_binary().string(), "--socket", d.socket().string()});
    return run(args);
  };
  struct Case {
    std::vector<std::string> args;
    std::string err;
  };
  const std::vector<Case> cases = {
      {{"run", "42"}, "palpactl: run 42: no such run\n"},
      {{"run", "42", "--json"}, "palpactl: run 42: no such run\n"},
      {{"export", "42"}, "palpactl: export 42: no such run\n"},
      {{"abort"}, "palpactl: abort: no exploration is running\n"},
  };
  for (const auto& c : cases) {
    const auto r = palpactl(c.args);
    EXPECT_EQ(r.exit_code, 1) << c.args[0] << r.err;
    EXPECT_EQ(r.err, c.err);
    EXPECT_TRUE(r.out.empty()) << c.args[0] << ": " << r.out;
  }
  auto r = palpactl({"runs"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "no runs stored\n");
  r = palpactl({"runs", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "") << "one line per run, and there is none";
  EXPECT_EQ(d.stop(), 0);
}

// Nothing answers on the configured FRI port: with --no-wait the run is refused at once with the
// reason, and nothing is started (the daemon stays idle).
TEST(DaemonPalpactl, ExploreIsRefusedWithoutTheRobotControllersStream) {
  Palpad d;
  ASSERT_TRUE(d.ready()) << d.log();
  auto r = run({palpactl_binary().string(), "--socket", d.socket().string(), "explore", "--label",
                "x", "--no-wait"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("no FRI monitoring message from the robot controller"), std::string::npos)
      << r.err;
  r = run({palpactl_binary().string(), "--socket", d.socket().string(), "status", "--json"});
  const json j = json::parse(r.out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.out;
  EXPECT_EQ(j["phase"], "idle");
  EXPECT_EQ(d.stop(), 0);
}

}  // namespace
// Without --no-wait, `explore` waits for the stream up to explorer.cell_wait_ms, saying so, then
// fails naming what never came.
TEST(DaemonPalpactl, ExploreWaitsForTheCellThenNamesWhatNeverCame) {
  Palpad d("", {}, -1, "explorer:\n  cell_wait_ms: 300\n");
  ASSERT_TRUE(d.ready()) << d.log();
  const auto r = run({palpactl_binary().string(), "--socket", d.socket().string(), "explore"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("waiting: the robot controller's FRI stream"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("explore: waited 0.3 s for the cell: no FRI monitoring message from the "
                       "robot controller yet"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(d.stop(), 0);
}

// While it waits, `status` says what for, another `explore` is refused, and `abort` ends the wait.
TEST(DaemonPalpactl, AWaitingExploreShowsInStatusAndIsAborted) {
  Palpad d("", {}, -1, "explorer:\n  cell_wait_ms: 600000\n");
  ASSERT_TRUE(d.ready()) << d.log();
  ChildOptions options;
  options.stdout_file = d.dir() / "explore.out";
  options.stderr_file = d.dir() / "explore.err";
  Child explore({palpactl_binary().string(), "--socket", d.socket().string(), "explore"}, options);
  json status;
  for (int i = 0; i < 300; ++i) {  // a hang guard, not a timing check
    const auto s =
        run({palpactl_binary().string(), "--socket", d.socket().string(), "status", "--json"});
    status = json::parse(s.out, nullptr, false);
    if (status.is_object() && status.value("phase", "") == "waiting") {
      break;
    }
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(status.is_object()) << d.log();
  EXPECT_EQ(status.value("phase", ""), "waiting") << status.dump();
  ASSERT_TRUE(status["waiting"].is_object()) << status.dump();
  EXPECT_EQ(status["waiting"].value("for", ""), "the robot controller's FRI stream");
  EXPECT_EQ(status["waiting"].value("limit_s", 0.0), 600.0);
  auto r =
      run({palpactl_binary().string(), "--socket", d.socket().string(), "explore", "--no-wait"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("another exploration is waiting for the cell"), std::string::npos) << r.err;
  r = run({palpactl_binary().string(), "--socket", d.socket().string(), "abort"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(explore.wait(30s), 1);
  EXPECT_NE(read_file(d.dir() / "explore.err").find("explore: aborted before the start"),
            std::string::npos)
      << read_file(d.dir() / "explore.err");
  r = run({palpactl_binary().string(), "--socket", d.socket().string(), "status", "--json"});
  status = json::parse(r.out, nullptr, false);
  ASSERT_TRUE(status.is_object()) << r.out;
  EXPECT_EQ(status.value("phase", ""), "idle");
  EXPECT_TRUE(status["waiting"].is_null());
  EXPECT_EQ(d.stop(), 0);
}

}  // namespace palpa::test
