// The operator of the palpa-sim program: `palpa-sim --control PATH` started as a process and
// driven with `palpa-sim operator` (its answers, refusals and exit codes), truth.json following
// the object in the cell, endpoints.json naming the socket, and a hostile client that does not stop
// the simulator from answering.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tools/sim/sim_process.hpp"

namespace palpa::sim {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using ::testing::HasSubstr;
using ::testing::StartsWith;

const std::string kSim = std::string(PALPA_BINARY_DIR) + "/tools/sim/palpa-sim";
const std::string kCatalog = std::string(PALPA_SOURCE_DIR) + "/config/catalog.yaml";

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "palpa-op-prog.XXXXXX").string();
    if (::mkdtemp(t.data()) == nullptr) {
      throw std::runtime_error("mkdtemp failed");
    }
    path = t;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

RunResult op(const std::vector<std::string>& args) {
  std::vector<std::string> all{"operator"};
  all.insert(all.end(), args.begin(), args.end());
  return run_to_end(kSim, all, 60s);
}

TEST(SimOperatorProgram, TheVerbDrivesTheHandsOfARunningSimulator) {
  TempDir dir;
  const fs::path rt = dir.path / "rt";
  const fs::path control = dir.path / "hands.sock";
  SimProcess sim(kSim, {"--catalog", kCatalog, "--object", "denkmit_m", "--seed", "3",
                        "--runtime-dir", rt.string(), "--control", control.string()});
  ASSERT_TRUE(sim.wait_ready(20s)) << sim.err();
  const auto endpoints = SimProcess::read_json((rt / "endpoints.json").string());
  EXPECT_EQ(endpoints["control"], control.string());
  EXPECT_EQ(endpoints["object"], "denkmit_m");
  struct stat st {};
  ASSERT_EQ(::stat(control.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777U, 0660U);
  const std::vector<std::string> at{"--control", control.string()};
  auto with = [&at](std::vector<std::string> words) {
    words.insert(words.begin(), at.begin(), at.end());
    return op(words);
  };

  // --object is what is there at start.
  auto status = with({"status"});
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_THAT(status.out, StartsWith("denkmit_m on its support between the fingers; gripper "));
  EXPECT_THAT(status.out, HasSubstr("arm at its loading pose"));

  auto refused = with({"place", "resin_block"});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_EQ(refused.err,
            "palpa-sim operator: refused: denkmit_m is between the fingers: take it away first "
            "(or swap)\n");
  EXPECT_EQ(refused.out, "");

  auto took = with({"take"});
  EXPECT_EQ(took.exit_code, 0) << took.err;
  EXPECT_EQ(took.out, "took denkmit_m away\n");
  EXPECT_EQ(SimProcess::read_json((rt / "truth.json").string())["object"], nullptr);
  auto nothing = with({"take"});
  EXPECT_EQ(nothing.exit_code, 1);
  EXPECT_THAT(nothing.err, HasSubstr("there is no object in the cell: nothing to take"));

  auto placed = with({"place", "resin_block"});
  EXPECT_EQ(placed.exit_code, 0) << placed.err;
  EXPECT_EQ(placed.out, "placed resin_block between the fingers\n");
  const auto truth = SimProcess::read_json((rt / "truth.json").string());
  EXPECT_EQ(truth["object"], "resin_block");
  EXPECT_EQ(truth["stiffness"]["model"], "rigid");
  EXPECT_DOUBLE_EQ(truth["mass"].get<double>(), 0.348);

  auto unknown = with({"swap", "teapot"});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.err, HasSubstr("unknown object 'teapot' (the catalog has: resin_block, "));
  auto fallen = with({"put-back"});
  EXPECT_EQ(fallen.exit_code, 1);
  EXPECT_THAT(fallen.err, HasSubstr("resin_block is between the fingers already"));

  // Through the runtime folder's endpoints.json, and as JSON.
  auto swapped = op({"--runtime-dir", rt.string(), "--json", "swap", "ycb_056_tennis_ball"});
  EXPECT_EQ(swapped.exit_code, 0) << swapped.err;
  const auto answer = nlohmann::json::parse(swapped.out);
  EXPECT_EQ(answer["ok"], true);
  EXPECT_EQ(answer["status"]["object"], "ycb_056_tennis_ball");
  EXPECT_EQ(answer["status"]["state"], "on_support");
  EXPECT_EQ(SimProcess::read_json((rt / "truth.json").string())["object"], "ycb_056_tennis_ball");

  // Bad requests: exit 2 with the reason.
  auto bad = with({"juggle"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, StartsWith("palpa-sim operator: unknown verb 'juggle': the verbs are "));
  auto extra = with({"take", "all"});
  EXPECT_EQ(extra.exit_code, 2);
  EXPECT_THAT(extra.err, HasSubstr("take: takes no argument, got 'all'"));
  auto usage = with({"place", "a", "b"});
  EXPECT_EQ(usage.exit_code, 2) << usage.err;
  auto nowhere = op({"status"});
  EXPECT_EQ(nowhere.exit_code, 2);
  EXPECT_THAT(nowhere.err, HasSubstr("give one of --control PATH or --runtime-dir DIR"));
  auto absent = op({"--control", (dir.path / "none.sock").string(), "status"});
  EXPECT_EQ(absent.exit_code, 2);
  EXPECT_THAT(absent.err, HasSubstr("cannot connect"));

  // A hostile client: a long line without an end. It is told and closed; the simulator answers on.
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, control.c_str(), sizeof address.sun_path - 1);
  ASSERT_EQ(::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  const std::string flood(64UL * 1024, 'x');
  (void)::send(fd, flood.data(), flood.size(), MSG_NOSIGNAL);  // may be cut short by the close
  std::string reply;
  char buffer[4096];
  ssize_t n = 0;
  while ((n = ::recv(fd, buffer, sizeof buffer, 0)) > 0) {
    reply.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  EXPECT_THAT(reply, HasSubstr("request longer than 1024 bytes: closing the connection"));
  auto after = with({"status"});
  EXPECT_EQ(after.exit_code, 0) << after.err;
  EXPECT_THAT(after.out, StartsWith("ycb_056_tennis_ball on its support"));

  EXPECT_EQ(sim.terminate(10s), 0) << sim.err();
  EXPECT_FALSE(fs::exists(control));  // gone with the simulator
}

TEST(SimOperatorProgram, TheDefaultSocketIsInTheRuntimeFolder) {
  TempDir dir;
  const fs::path rt = dir.path / "rt";
  SimProcess sim(kSim,
                 {"--catalog", kCatalog, "--object", "resin_block", "--runtime-dir", rt.string()});
  ASSERT_TRUE(sim.wait_ready(20s)) << sim.err();
  const auto endpoints = SimProcess::read_json((rt / "endpoints.json").string());
  EXPECT_EQ(endpoints["control"], (rt / "operator.sock").string());
  auto status = op({"--runtime-dir", rt.string(), "status"});
  EXPECT_EQ(status.exit_code, 0) << status.err;
  EXPECT_THAT(status.out, StartsWith("resin_block on its support"));
  EXPECT_EQ(sim.terminate(10s), 0) << sim.err();

  // A control path that is not a socket: palpa-sim says so and exits 1.
  const fs::path file = dir.path / "file";
  { std::ofstream(file) << "x"; }
  auto r = run_to_end(kSim, {"--catalog", kCatalog, "--object", "resin_block", "--runtime-dir",
                             rt.string(), "--control", file.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("control socket " + file.string() + ": exists and is not a socket"));
}

}  // namespace
}  // namespace palpa::sim
