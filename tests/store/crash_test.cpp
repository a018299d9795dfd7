// kill -9 of a process writing to the store, at random moments: the database stays consistent, the
// run is marked interrupted at the next open, and every sample committed before the kill is there.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "estimation/trace.hpp"
#include "store/store.hpp"

extern char** environ;

namespace palpa::store {
namespace {

namespace fs = std::filesystem;

struct Killed {
  long long run = 0;
  long committed = 0;  // samples the writer saw committed before it died
};

// Starts the writer, waits for `commits` commit lines and `extra` more microseconds, kills it.
Killed run_and_kill(const fs::path& db, int commits, int extra_us) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  std::string exe = PALPA_STORE_CRASH_WRITER;
  std::string arg = db.string();
  char* argv[] = {exe.data(), arg.data(), nullptr};
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv, environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  FILE* out = ::fdopen(fds[0], "r");
  Killed k;
  char line[128];
  int seen = 0;
  while (seen < commits && std::fgets(line, sizeof line, out) != nullptr) {
    if (std::sscanf(line, "committed %lld %ld", &k.run, &k.committed) == 2) {
      ++seen;
    }
  }
  std::this_thread::sleep_for(std::chrono::microseconds(extra_us));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the writer ended by itself";
  // Lines printed before the kill are still in the pipe.
  while (std::fgets(line, sizeof line, out) != nullptr) {
    (void)std::sscanf(line, "committed %lld %ld", &k.run, &k.committed);
  }
  std::fclose(out);
  return k;
}

std::string integrity(const fs::path& db) {
  sqlite3* c = nullptr;
  sqlite3_open(db.c_str(), &c);
  sqlite3_stmt* s = nullptr;
  std::string result = "no answer";
  if (sqlite3_prepare_v2(c, "PRAGMA integrity_check", -1, &s, nullptr) == SQLITE_OK &&
      sqlite3_step(s) == SQLITE_ROW) {
    result = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
  }
  sqlite3_finalize(s);
  sqlite3_close(c);
  return result;
}

TEST(StoreCrash, KillNineAtRandomMomentsLeavesAConsistentDatabaseWithTheRunInterrupted) {
  const fs::path dir =
      fs::temp_directory_path() / ("palpa_store_crash_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path db = dir / "palpa.db";
  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  SCOPED_TRACE("seed " + std::to_string(seed));
  constexpr int kKills = 6;
  for (int round = 0; round < kKills; ++round) {
    const int commits = std::uniform_int_distribution<int>(1, 8)(rng);
    const int extra_us = std::uniform_int_distribution<int>(0, 20000)(rng);
    SCOPED_TRACE("round " + std::to_string(round) + ": killed after " + std::to_string(commits) +
                 " commits + " + std::to_string(extra_us) + " us");
    const Killed k = run_and_kill(db, commits, extra_us);
    ASSERT_EQ(k.run, round + 1);
    ASSERT_GE(k.committed, 50 * commits);

    EXPECT_EQ(integrity(db), "ok");
    auto store = Store::open(db);
    ASSERT_TRUE(store.ok()) << store.error().message;
    EXPECT_EQ(integrity(db), "ok");
    auto info = (*store)->get_run(k.run);
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->status, RunStatus::kInterrupted);
    EXPECT_EQ(info->reason, kInterruptedReason);
    EXPECT_GE(info->samples, k.committed);
    // What survived is a prefix of what was written: no gap, no reordering.
    std::ostringstream out;
    ASSERT_TRUE((*store)->export_trace(k.run, out).ok());
    std::istringstream in(out.str());
    auto trace = estimation::read_trace(in);
    ASSERT_TRUE(trace.ok()) << trace.error().message;
    ASSERT_EQ(trace->samples.size(), static_cast<std::size_t>(info->samples));
    for (std::size_t i = 0; i < trace->samples.size(); ++i) {
      ASSERT_EQ(trace->samples[i].f1(0), static_cast<double>(i));
    }
    auto runs = (*store)->list_runs();
    ASSERT_TRUE(runs.ok());
    ASSERT_EQ(runs->size(), static_cast<std::size_t>(round + 1));
    for (const RunInfo& r : *runs) {
      EXPECT_EQ(r.status, RunStatus::kInterrupted);
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace palpa::store
