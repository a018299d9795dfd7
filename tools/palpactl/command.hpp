// The command table of palpactl. A command lives in its own cmd_NAME.cpp and registers itself with
// PALPACTL_COMMAND; main.cpp parses the command line and runs the chosen one.
#pragma once

#include <CLI/CLI.hpp>

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace palpactl {

// Exit codes of interfaces.md.
enum ExitCode : int { kOk = 0, kFailed = 1, kUsage = 2, kUnreachable = 3 };

struct GlobalOptions {
  std::string socket;  // --socket, else $PALPA_SOCKET, else the default path
  bool json = false;   // --json: JSON only on stdout, one object per result
};

// A command adds its subcommand and options to `app` and returns the function that runs it once
// the command line has been parsed. A plain function and a fixed table, so that registering a
// command during static initialisation cannot throw (cert-err58-cpp).
using CommandSetup = std::function<int()> (*)(CLI::App& app, const GlobalOptions& global);

struct CommandEntry {
  const char* name = nullptr;
  CommandSetup setup = nullptr;
};

struct CommandTable {
  std::array<CommandEntry, 32> entries{};
  std::size_t count = 0;
  std::size_t overflow = 0;  // registrations beyond the table: main refuses to run
};
CommandTable& command_table() noexcept;

struct CommandRegistrar {
  CommandRegistrar(const char* name, CommandSetup setup) noexcept {
    CommandTable& t = command_table();
    if (t.count < t.entries.size()) {
      t.entries[t.count++] = {name, setup};
    } else {
      ++t.overflow;
    }
  }
};

}  // namespace palpactl

#define PALPACTL_CONCAT_INNER(a, b) a##b
#define PALPACTL_CONCAT(a, b) PALPACTL_CONCAT_INNER(a, b)
#define PALPACTL_COMMAND(name, setup)                                                            \
  static const ::palpactl::CommandRegistrar PALPACTL_CONCAT(palpactl_registrar_, __LINE__)(name, \
                                                                                           setup)
