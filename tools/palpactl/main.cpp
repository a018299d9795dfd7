// palpactl: the command-line client of palpad and the offline tools (estimate, model, recognize).
#include <cstdlib>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "tools/palpactl/command.hpp"

namespace palpactl {

std::vector<CommandEntry>& command_table() {
  static std::vector<CommandEntry> table;
  return table;
}

}  // namespace palpactl

namespace {
constexpr const char* kDefaultSocket = "/run/palpa/palpad.sock";
}

int main(int argc, char** argv) {
  using namespace palpactl;
  CLI::App app{"palpactl: drive palpad, and run palpa's offline tools"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("palpactl ") + PALPA_VERSION);

  GlobalOptions global;
  if (const char* env = std::getenv("PALPA_SOCKET"); env != nullptr && *env != '\0') {
    global.socket = env;
  } else {
    global.socket = kDefaultSocket;
  }
  app.add_option("--socket", global.socket,
                 "palpad's socket (default $PALPA_SOCKET or " + std::string(kDefaultSocket) + ")");
  app.add_flag("--json", global.json, "print JSON only, one object per result");

  std::vector<std::pair<CLI::App*, std::function<int()>>> runners;
  for (const auto& entry : command_table()) {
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
