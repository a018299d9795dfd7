// Reading a configuration file and writing the effective configuration, both by walking the one
// key table of keys.cpp.
#include "config/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "config/keys.hpp"
#include "palpa/errno_text.hpp"

namespace palpa::daemon {

namespace fs = std::filesystem;
using namespace config_schema;

Config parse_config(std::string_view yaml, const fs::path& base_dir, ModelFile model) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    throw ConfigError("line " + std::to_string(e.mark.line + 1) + ", column " +
                      std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  try {
    if (!root.IsDefined() || root.IsNull()) {
      fail_at("configuration", "is empty");
    }
    Config c;
    SectionReader top(root, "", base_dir);
    read_keys(top, c, config_keys(), ReadContext{c, model});
    return c;
  } catch (const YAML::Exception& e) {
    // Not expected (every access is checked), but a yaml-cpp surprise must still name a place.
    throw ConfigError("line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

Config load_config(const fs::path& file, ModelFile model) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(file, ec).lexically_normal();
  std::ifstream in(absolute, std::ios::binary);
  if (!in) {
    throw ConfigError(file.string() + ": cannot read: " + palpa::errno_text(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  Config c = parse_config(text.str(), absolute.parent_path(), model);
  c.source = absolute;
  return c;
}

std::string to_yaml(const Config& config) {
  YAML::Emitter out;
  write_keys(out, config, config_keys());
  return std::string(out.c_str()) + "\n";
}

std::string_view to_string(LogLevel v) {
  return name_of(v, kLogLevels);
}
std::string_view to_string(FriFraming v) {
  return name_of(v, kFramings);
}
std::string_view to_string(GripperTransport v) {
  return name_of(v, kGripperTransports);
}
std::string_view to_string(FingerTransport v) {
  return name_of(v, kFingerTransports);
}
std::string_view to_string(CalibrationModel v) {
  return name_of(v, kCalibrationModels);
}
std::string_view to_string(AbortAction v) {
  return name_of(v, kAbortActions);
}

}  // namespace palpa::daemon
