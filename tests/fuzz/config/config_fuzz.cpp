// libFuzzer target: palpad's configuration loader from text (config/config.hpp, parse_config).
// Any text is either a Config or a ConfigError with a message; nothing else may escape (no other
// exception, no crash). A configuration that loads writes back (to_yaml) as YAML that loads to the
// same Config, as config.hpp promises.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "config/config.hpp"

using namespace palpa::daemon;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // Relative paths resolve against the shipped configurations' folder, as for config/*.yaml.
  const std::filesystem::path base = PALPA_SOURCE_DIR "/config";
  Config config;
  try {
    config = parse_config(text, base, ModelFile::kMayBeMissing);
  } catch (const ConfigError& e) {
    if (std::string_view(e.what()).empty()) {
      std::abort();
    }
    return 0;
  }
  try {
    Config again = parse_config(to_yaml(config), base, ModelFile::kMayBeMissing);
    again.source = config.source;
    if (!(again == config)) {
      // Both written out, for the diff that shows which key did not survive.
      std::fprintf(stderr, "--- loaded:\n%s\n--- reloaded:\n%s\n", to_yaml(config).c_str(),
                   to_yaml(again).c_str());
      std::abort();
    }
  } catch (const ConfigError&) {
    std::abort();  // what loaded once must load again from its own YAML
  }
  return 0;
}
