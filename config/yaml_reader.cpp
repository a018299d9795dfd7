// SectionReader and the scalar parsers of the configuration (yaml_reader.hpp).
#include "config/yaml_reader.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <system_error>

#include "palpa/utf8.hpp"

namespace palpa::daemon::config_schema {

namespace fs = std::filesystem;

void fail_at(const std::string& path, const std::string& reason) {
  throw ConfigError(path + ": " + reason);
}

std::string join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string format_number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Scalar:
      return "\"" + n.Scalar() + "\"";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    default:
      return "nothing";
  }
}

std::optional<long long> parse_integer(const std::string& text) {
  std::string_view s = text;
  int base = 10;
  bool negative = false;
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
    negative = s[0] == '-';
    s.remove_prefix(1);
  }
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    s.remove_prefix(2);
  }
  unsigned long long v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (s.empty() || r.ec != std::errc{} || r.ptr != s.data() + s.size() ||
      v > static_cast<unsigned long long>(std::numeric_limits<long long>::max())) {
    return std::nullopt;
  }
  const auto sv = static_cast<long long>(v);
  return negative ? -sv : sv;
}

std::optional<double> parse_double(const std::string& text) {
  double v = 0;
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') {
    ++b;
  }
  const auto r = std::from_chars(b, e, v);
  if (b == e || r.ec != std::errc{} || r.ptr != e || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

SectionReader::SectionReader(const YAML::Node& node, std::string path, fs::path base_dir)
    : path_(std::move(path)), base_dir_(std::move(base_dir)) {
  if (!node.IsDefined() || node.IsNull()) {
    return;
  }
  if (!node.IsMap()) {
    fail_at(path_.empty() ? std::string("configuration") : path_,
            "must be a map, got " + describe(node));
  }
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) {
      fail_at(path_.empty() ? std::string("configuration") : path_, "keys must be names");
    }
    const std::string key = kv.first.Scalar();
    if (entries_.count(key) != 0) {
      fail_at(join(path_, key),
              "duplicate key (line " + std::to_string(kv.first.Mark().line + 1) + ")");
    }
    entries_.emplace(key, kv.second);
    order_.push_back(key);
  }
}

bool SectionReader::has(const std::string& key) const {
  const auto it = entries_.find(key);
  return it != entries_.end() && !it->second.IsNull();
}

YAML::Node SectionReader::take(const std::string& key) {
  used_.insert(key);
  const auto it = entries_.find(key);
  if (it == entries_.end() || it->second.IsNull()) {
    return YAML::Node(YAML::NodeType::Undefined);
  }
  return it->second;
}

YAML::Node SectionReader::require(const std::string& key) {
  YAML::Node n = take(key);
  if (!n.IsDefined()) {
    fail_at(key_path(key), "required key missing");
  }
  return n;
}

std::string SectionReader::scalar(const std::string& key, const YAML::Node& n,
                                  std::string_view what) const {
  if (!n.IsScalar()) {
    fail_at(key_path(key), "must be " + std::string(what) + ", got " + describe(n));
  }
  return n.Scalar();
}

void SectionReader::number(const std::string& key, double& out, double lo, double hi,
                           bool required) {
  const YAML::Node n = required ? require(key) : take(key);
  if (!n.IsDefined()) {
    return;
  }
  const auto v = parse_double(scalar(key, n, "a number"));
  if (!v) {
    fail_at(key_path(key), "must be a number, got " + describe(n));
  }
  if (*v < lo || *v > hi) {
    fail_at(key_path(key), "must be " + format_number(lo) + ".." + format_number(hi) + ", got " +
                               format_number(*v));
  }
  out = *v;
}

void SectionReader::boolean(const std::string& key, bool& out) {
  const YAML::Node n = take(key);
  if (!n.IsDefined()) {
    return;
  }
  const std::string s = scalar(key, n, "true or false");
  if (s == "true" || s == "yes" || s == "on") {
    out = true;
  } else if (s == "false" || s == "no" || s == "off") {
    out = false;
  } else {
    fail_at(key_path(key), "must be true or false, got " + describe(n));
  }
}

void SectionReader::string(const std::string& key, std::string& out, bool required) {
  const YAML::Node n = required ? require(key) : take(key);
  if (!n.IsDefined()) {
    return;
  }
  out = scalar(key, n, "a string");
  if (!palpa::is_utf8(out)) {
    fail_at(key_path(key), "must be UTF-8 text, got bytes that are not");
  }
  if (required && out.empty()) {
    fail_at(key_path(key), "must not be empty");
  }
}

void SectionReader::path_value(const std::string& key, fs::path& out, bool required) {
  std::string s;
  string(key, s, required);
  if (s.empty()) {
    if (has(key)) {
      fail_at(key_path(key), "must not be empty");
    }
    return;
  }
  const fs::path p(s);
  out = p.is_absolute() ? p.lexically_normal() : (base_dir_ / p).lexically_normal();
}

void SectionReader::finish() const {
  for (const auto& key : order_) {
    if (used_.count(key) == 0) {
      fail_at(key_path(key), "unknown key");
    }
  }
}

}  // namespace palpa::daemon::config_schema
