// palpactl: the command-line client of palpad and the offline tools (estimate, model, recognize).
#include <cstdlib>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "palpa/program_main.hpp"
#include "tools/palpactl/command.hpp"

namespace palpactl {

CommandTable& command_table() noexcept {
  static CommandTable table;
  return table;
}

}  // namespace palpactl

namespace {

constexpr const char* kDefaultSocket = "/run/palpa/palpad.sock";

int run_main(int argc, char** argv) {
  using namespace palpactl;
  CLI::App app{"palpactl: drive palpad, and run palpa's offline tools"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("palpactl ") + PALPA_VERSION);

  GlobalOptions global;
  // palpactl reads its environment before any thread.
  // NOLINTNEXTLINE(concurrency-mt-unsafe)
  if (const char* env = std::getenv("PALPA_SOCKET"); env != nullptr && *env != '\0') {
    global.socket = env;
  } else {
    global.socket = kDefaultSocket;
  }
  app.add_option("--socket", global.socket,
                 "palpad's socket (default $PALPA_SOCKET or " + std::string(kDefaultSocket) + ")");
  app.add_flag("--json", global.json, "print JSON only, one object per result");

  const CommandTable& table = command_table();
  if (table.overflow != 0) {
    std::cerr << "palpactl: " << table.overflow << " command(s) beyond the command table's "
              << table.entries.size() << " entries (tools/palpactl/command.hpp)\n";
    return palpa::kExitSoftware;  // a build that cannot work
  }
  std::vector<std::pair<CLI::App*, std::function<int()>>> runners;
  for (std::size_t i = 0; i < table.count; ++i) {
    const CommandEntry& entry = table.entries[i];
    auto* sub = app.add_subcommand(entry.name);
    // Every command takes --json after its name as well.
    sub->add_flag("--json", global.json, "print JSON only, one object per result");
    runners.emplace_back(sub, entry.setup(*sub, global));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kUsage;
  }
  for (auto& [sub, runner] : runners) {
    if (sub->parsed()) {
      try {
        return runner();
      } catch (const nlohmann::json::exception& e) {
        // The commands read the daemon's answers defensively; this is the last line for an answer
        // of a shape no command expected.
        std::cerr << "palpactl: " << sub->get_name()
                  << ": palpad's answer has an unexpected shape: " << e.what() << "\n";
        return kFailed;
      }
    }
  }
  return kUsage;
}

}  // namespace

int main(int argc, char** argv) {
  return palpa::run_program("palpactl", [&] { return run_main(argc, argv); });
}
