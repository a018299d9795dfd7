// Reading one YAML map of the configuration: SectionReader takes the schema's keys one by one with
// their key path for messages ("fri.send_period_ms: must be 1..100, got 0") and rejects the keys
// the schema does not name, so a typo never passes silently. The key table (key_table.hpp) calls
// it.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "config/config.hpp"

namespace palpa::daemon::config_schema {

// The names of an enumeration's values as the YAML file spells them.
template <class E, std::size_t N>
using Names = std::array<std::pair<const char*, E>, N>;

[[noreturn]] void fail_at(const std::string& path, const std::string& reason);
std::string join(const std::string& path, std::string_view key);
std::string format_number(double v);
// What a node holds, for "got ..." in messages.
std::string describe(const YAML::Node& n);
std::optional<long long> parse_integer(const std::string& text);
std::optional<double> parse_double(const std::string& text);

template <class E, std::size_t N>
std::string_view name_of(E v, const Names<E, N>& names) {
  for (const auto& [name, value] : names) {
    if (value == v) {
      return name;
    }
  }
  return "?";
}

template <class E, std::size_t N>
E parse_enum(const std::string& where, const YAML::Node& n, const Names<E, N>& names) {
  if (n.IsScalar()) {
    for (const auto& [name, value] : names) {
      if (n.Scalar() == name) {
        return value;
      }
    }
  }
  std::string list;
  for (const auto& [name, value] : names) {
    list += (list.empty() ? "" : ", ") + std::string("\"") + name + "\"";
  }
  fail_at(where, "must be one of " + list + ", got " + describe(n));
}

// One YAML map of the schema, with its key path. Keys are taken one by one; finish() rejects the
// rest. A key whose value is null counts as absent (so `controller_address: ~` means none).
class SectionReader {
 public:
  SectionReader(const YAML::Node& node, std::string path, std::filesystem::path base_dir);

  const std::string& path() const { return path_; }
  const std::filesystem::path& base_dir() const { return base_dir_; }
  std::string key_path(std::string_view key) const { return join(path_, key); }

  bool has(const std::string& key) const;
  // The value of a key, marked as used; undefined when absent or null.
  YAML::Node take(const std::string& key);
  YAML::Node require(const std::string& key);
  SectionReader section(const std::string& key) { return {take(key), key_path(key), base_dir_}; }
  // The key's scalar text, or a type error.
  std::string scalar(const std::string& key, const YAML::Node& n, std::string_view what) const;

  template <class Int>
  void integer(const std::string& key, Int& out, long long lo, long long hi,
               bool required = false) {
    const YAML::Node n = required ? require(key) : take(key);
    if (!n.IsDefined()) {
      return;
    }
    const auto v = parse_integer(scalar(key, n, "an integer"));
    if (!v) {
      fail_at(key_path(key), "must be an integer, got " + describe(n));
    }
    if (*v < lo || *v > hi) {
      fail_at(key_path(key), "must be " + std::to_string(lo) + ".." + std::to_string(hi) +
                                 ", got " + std::to_string(*v));
    }
    out = static_cast<Int>(*v);
  }

  void number(const std::string& key, double& out, double lo, double hi, bool required = false);
  void boolean(const std::string& key, bool& out);
  void string(const std::string& key, std::string& out, bool required = false);
  // A path; relative ones resolve against the configuration file's folder.
  void path_value(const std::string& key, std::filesystem::path& out, bool required = false);

  template <class E, std::size_t N>
  void enumeration(const std::string& key, E& out, const Names<E, N>& names,
                   bool required = false) {
    const YAML::Node n = required ? require(key) : take(key);
    if (!n.IsDefined()) {
      return;
    }
    out = parse_enum(key_path(key), n, names);
  }

  // Every key the schema did not take is an error.
  void finish() const;

 private:
  std::string path_;
  std::filesystem::path base_dir_;
  std::map<std::string, YAML::Node> entries_;
  std::vector<std::string> order_;
  std::set<std::string> used_;
};

}  // namespace palpa::daemon::config_schema
