// The configuration schema: every key, its type, its range and its default, in one place. Each
// section is read through a SectionReader that knows the key path for messages and rejects keys the
// schema does not name, so a typo never passes silently.
#include "daemon/config.hpp"

#include <arpa/inet.h>
#include <sys/un.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>

#include "estimation/recognition/recognizer.hpp"

namespace palpa::daemon {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail_at(const std::string& path, const std::string& reason) {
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

// What a node holds, for "got ..." in messages.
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

bool is_ip_address(const std::string& s) {
  unsigned char buf[sizeof(struct in6_addr)];
  return inet_pton(AF_INET, s.c_str(), buf) == 1 || inet_pton(AF_INET6, s.c_str(), buf) == 1;
}

// One YAML map of the schema, with its key path. Keys are taken one by one; finish() rejects the
// rest. A key whose value is null counts as absent (so `controller_address: ~` means none).
class SectionReader {
 public:
  SectionReader(const YAML::Node& node, std::string path, fs::path base_dir)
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

  const std::string& path() const { return path_; }
  std::string key_path(std::string_view key) const { return join(path_, key); }

  bool has(const std::string& key) const {
    const auto it = entries_.find(key);
    return it != entries_.end() && !it->second.IsNull();
  }

  // The value of a key, marked as used; undefined when absent or null.
  YAML::Node take(const std::string& key) {
    used_.insert(key);
    const auto it = entries_.find(key);
    if (it == entries_.end() || it->second.IsNull()) {
      return YAML::Node(YAML::NodeType::Undefined);
    }
    return it->second;
  }

  YAML::Node require(const std::string& key) {
    YAML::Node n = take(key);
    if (!n.IsDefined()) {
      fail_at(key_path(key), "required key missing");
    }
    return n;
  }

  SectionReader section(const std::string& key) { return {take(key), key_path(key), base_dir_}; }

  // The key's scalar text, or a type error.
  std::string scalar(const std::string& key, const YAML::Node& n, std::string_view what) const {
    if (!n.IsScalar()) {
      fail_at(key_path(key), "must be " + std::string(what) + ", got " + describe(n));
    }
    return n.Scalar();
  }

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

  void number(const std::string& key, double& out, double lo, double hi, bool required = false) {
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

  void boolean(const std::string& key, bool& out) {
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

  void string(const std::string& key, std::string& out, bool required = false) {
    const YAML::Node n = required ? require(key) : take(key);
    if (!n.IsDefined()) {
      return;
    }
    out = scalar(key, n, "a string");
    if (required && out.empty()) {
      fail_at(key_path(key), "must not be empty");
    }
  }

  // A path; relative ones resolve against the configuration file's folder.
  void path_value(const std::string& key, fs::path& out, bool required = false) {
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

  template <class E, std::size_t N>
  void enumeration(const std::string& key, E& out,
                   const std::array<std::pair<const char*, E>, N>& names, bool required = false) {
    const YAML::Node n = required ? require(key) : take(key);
    if (!n.IsDefined()) {
      return;
    }
    out = parse_enum(key_path(key), n, names);
  }

  template <class E, std::size_t N>
  static E parse_enum(const std::string& where, const YAML::Node& n,
                      const std::array<std::pair<const char*, E>, N>& names) {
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

  // Every key the schema did not take is an error.
  void finish() const {
    for (const auto& key : order_) {
      if (used_.count(key) == 0) {
        fail_at(key_path(key), "unknown key");
      }
    }
  }

 private:
  std::string path_;
  fs::path base_dir_;
  std::map<std::string, YAML::Node> entries_;
  std::vector<std::string> order_;
  std::set<std::string> used_;
};

constexpr std::array<std::pair<const char*, LogLevel>, 7> kLogLevels{
    {{"trace", LogLevel::trace},
     {"debug", LogLevel::debug},
     {"info", LogLevel::info},
     {"warn", LogLevel::warn},
     {"error", LogLevel::error},
     {"critical", LogLevel::critical},
     {"off", LogLevel::off}}};
constexpr std::array<std::pair<const char*, FriFraming>, 2> kFramings{
    {{"1.x", FriFraming::v1}, {"2.7", FriFraming::v2_7}}};
constexpr std::array<std::pair<const char*, FriQuality>, 4> kQualities{
    {{"poor", FriQuality::poor},
     {"fair", FriQuality::fair},
     {"good", FriQuality::good},
     {"excellent", FriQuality::excellent}}};
constexpr std::array<std::pair<const char*, GripperTransport>, 4> kGripperTransports{
    {{"tcp", GripperTransport::tcp},
     {"udp", GripperTransport::udp},
     {"serial", GripperTransport::serial},
     {"can", GripperTransport::can}}};
constexpr std::array<std::pair<const char*, FingerTransport>, 3> kFingerTransports{
    {{"serial", FingerTransport::serial},
     {"tcp", FingerTransport::tcp},
     {"wsg_script", FingerTransport::wsg_script}}};
constexpr std::array<std::pair<const char*, CalibrationModel>, 2> kCalibrationModels{
    {{"linear", CalibrationModel::linear}, {"network", CalibrationModel::network}}};
constexpr std::array<std::pair<const char*, Phase>, 5> kPhases{
    {{"pad_calibration", Phase::pad_calibration},
     {"contact", Phase::contact},
     {"rotate", Phase::rotate},
     {"squeeze", Phase::squeeze},
     {"slide", Phase::slide}}};
constexpr std::array<std::pair<const char*, AbortAction>, 2> kAbortActions{
    {{"hold", AbortAction::hold}, {"open", AbortAction::open}}};

// The WSG 50's serial driver table (protocols.md §1.1) and the rates Linux termios can set.
constexpr std::array<std::uint32_t, 8> kGripperBauds{1200,  2400,  4800,  9600,
                                                     19200, 38400, 57600, 115200};
constexpr std::array<std::uint32_t, 14> kFingerBauds{9600,    19200,   38400,   57600,  115200,
                                                     230400,  460800,  500000,  921600, 1000000,
                                                     1500000, 2000000, 3000000, 4000000};

template <class E, std::size_t N>
std::string_view name_of(E v, const std::array<std::pair<const char*, E>, N>& names) {
  for (const auto& [name, value] : names) {
    if (value == v) {
      return name;
    }
  }
  return "?";
}

template <std::size_t N>
void check_baud(const std::string& where, std::uint32_t baud,
                const std::array<std::uint32_t, N>& allowed) {
  if (std::find(allowed.begin(), allowed.end(), baud) == allowed.end()) {
    std::string list;
    for (auto b : allowed) {
      list += (list.empty() ? "" : ", ") + std::to_string(b);
    }
    fail_at(where, "must be one of " + list + ", got " + std::to_string(baud));
  }
}

void read_api(SectionReader s, ApiConfig& c) {
  s.path_value("socket", c.socket);
  // sun_path holds 108 bytes including the terminating NUL.
  constexpr std::size_t kMaxSocketPath = sizeof(sockaddr_un::sun_path) - 1;
  if (c.socket.native().size() > kMaxSocketPath) {
    fail_at(s.key_path("socket"), "must be at most " + std::to_string(kMaxSocketPath) +
                                      " bytes long, got " +
                                      std::to_string(c.socket.native().size()));
  }
  if (const YAML::Node n = s.take("mode"); n.IsDefined()) {
    std::string text = s.scalar("mode", n, "an octal file mode");
    std::string_view digits = text;
    if (digits.size() > 2 && digits[0] == '0' && digits[1] == 'o') {
      digits.remove_prefix(2);
    }
    unsigned v = 0;
    const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), v, 8);
    if (digits.empty() || r.ec != std::errc{} || r.ptr != digits.data() + digits.size() ||
        v > 0777) {
      fail_at(s.key_path("mode"), "must be an octal file mode 0..0777, got " + describe(n));
    }
    c.mode = v;
  }
  s.string("group", c.group);
  s.integer("max_line_bytes", c.max_line_bytes, 256, 16 << 20);
  s.integer("max_clients", c.max_clients, 1, 4096);
  s.integer("client_write_buffer_bytes", c.client_write_buffer_bytes, 4096, 1 << 30);
  s.finish();
}

void read_logging(SectionReader s, LoggingConfig& c) {
  s.enumeration("level", c.level, kLogLevels);
  s.finish();
}

void read_realtime(SectionReader s, RealtimeConfig& c) {
  if (const YAML::Node n = s.take("priority"); n.IsDefined()) {
    const std::string text = n.IsScalar() ? n.Scalar() : std::string();
    if (text == "off" || text == "false" || text == "no") {
      c.priority = 0;
    } else {
      const auto v = n.IsScalar() ? parse_integer(text) : std::nullopt;
      if (!v || *v < 1 || *v > 99) {
        fail_at(s.key_path("priority"),
                "must be 1..99 or off, got " + (v ? std::to_string(*v) : describe(n)));
      }
      c.priority = static_cast<int>(*v);
    }
  }
  s.boolean("mlockall", c.mlockall);
  s.finish();
}

void read_fri(SectionReader s, FriConfig& c) {
  s.string("local_address", c.local_address);
  if (!is_ip_address(c.local_address)) {
    fail_at(s.key_path("local_address"), "must be an IP address, got \"" + c.local_address + "\"");
  }
  s.integer("port", c.port, 1, 65535);
  s.string("controller_address", c.controller_address);
  if (!c.controller_address.empty() && !is_ip_address(c.controller_address)) {
    fail_at(s.key_path("controller_address"),
            "must be an IP address, got \"" + c.controller_address + "\"");
  }
  s.integer("send_period_ms", c.send_period_ms, 1, 100, true);
  s.enumeration("framing", c.framing, kFramings);
  s.enumeration("min_quality", c.min_quality, kQualities);
  s.number("late_margin_ms", c.late_margin_ms, 0.01, 100.0);
  if (c.late_margin_ms >= c.send_period_ms) {
    fail_at(s.key_path("late_margin_ms"), "must be less than fri.send_period_ms (" +
                                              std::to_string(c.send_period_ms) + "), got " +
                                              format_number(c.late_margin_ms));
  }
  s.integer("timeout_ms", c.timeout_ms, 1, 10000);
  if (c.timeout_ms < c.send_period_ms) {
    fail_at(s.key_path("timeout_ms"), "must be at least fri.send_period_ms (" +
                                          std::to_string(c.send_period_ms) + "), got " +
                                          std::to_string(c.timeout_ms));
  }
  s.finish();
}

void read_gripper(SectionReader s, GripperConfig& c) {
  s.enumeration("transport", c.transport, kGripperTransports);
  const std::string transport(name_of(c.transport, kGripperTransports));
  const bool networked =
      c.transport == GripperTransport::tcp || c.transport == GripperTransport::udp;
  s.string("host", c.host);
  if (networked && c.host.empty()) {
    fail_at(s.key_path("host"), "required for transport " + transport);
  }
  if (c.transport == GripperTransport::udp) {
    c.port = 1500;  // the UDP example launch's gripper port (protocols.md §1.1)
  }
  s.integer("port", c.port, 1, 65535);
  s.integer("local_port", c.local_port, 1, 65535);
  s.string("device", c.device);
  if (c.transport == GripperTransport::serial && c.device.empty()) {
    fail_at(s.key_path("device"), "required for transport serial");
  }
  s.integer("baud", c.baud, 1, 4000000);
  check_baud(s.key_path("baud"), c.baud, kGripperBauds);
  {
    SectionReader can = s.section("can");
    can.string("interface", c.can.interface);
    if (c.can.interface.empty() || c.can.interface.size() >= 16) {  // IFNAMSIZ
      fail_at(can.key_path("interface"),
              "must be a network interface name, got \"" + c.can.interface + "\"");
    }
    can.integer("tx_id", c.can.tx_id, 0, 0x7FF);
    if (can.has("rx_id")) {
      std::uint32_t rx = 0;
      can.integer("rx_id", rx, 0, 0x7FF);
      c.can.rx_id = rx;
    } else {
      can.take("rx_id");
    }
    can.finish();
  }
  s.integer("timeout_ms", c.timeout_ms, 10, 60000);
  s.integer("auto_update_period_ms", c.auto_update_period_ms, 0, 65535);
  s.number("force_limit", c.force_limit, 5.0, 80.0);
  s.finish();
}

FingerConfig read_finger(SectionReader s, int index) {
  FingerConfig c;
  c.name = "finger" + std::to_string(index + 1);
  c.script_finger = index;
  s.string("name", c.name);
  if (c.name.empty()) {
    fail_at(s.key_path("name"), "must not be empty");
  }
  s.enumeration("transport", c.transport, kFingerTransports, true);
  s.string("device", c.device);
  if (c.transport == FingerTransport::serial && c.device.empty()) {
    fail_at(s.key_path("device"), "required for transport serial");
  }
  s.integer("baud", c.baud, 1, 4000000);
  check_baud(s.key_path("baud"), c.baud, kFingerBauds);
  s.string("host", c.host);
  if (c.transport == FingerTransport::tcp && c.host.empty()) {
    fail_at(s.key_path("host"), "required for transport tcp");
  }
  if (c.transport == FingerTransport::tcp && !s.has("port")) {
    fail_at(s.key_path("port"), "required for transport tcp");
  }
  s.integer("port", c.port, 1, 65535);
  s.integer("script_finger", c.script_finger, 0, 1);
  {
    if (!s.has("calibration")) {
      fail_at(s.key_path("calibration"), "required key missing");
    }
    SectionReader calibration = s.section("calibration");
    calibration.enumeration("model", c.calibration_model, kCalibrationModels);
    calibration.path_value("file", c.calibration_file, true);
    calibration.finish();
  }
  s.integer("timeout_ms", c.timeout_ms, 1, 10000);
  s.integer("fault_time_ms", c.fault_time_ms, 1, 60000);
  if (c.fault_time_ms < c.timeout_ms) {
    fail_at(s.key_path("fault_time_ms"), "must be at least " + s.key_path("timeout_ms") + " (" +
                                             std::to_string(c.timeout_ms) + "), got " +
                                             std::to_string(c.fault_time_ms));
  }
  s.finish();
  return c;
}

void read_fingers(const YAML::Node& n, const fs::path& base_dir, std::array<FingerConfig, 2>& out) {
  if (!n.IsDefined() || n.IsNull()) {
    fail_at("fingers", "required key missing");
  }
  if (!n.IsSequence()) {
    fail_at("fingers", "must be a list of 2 fingers, got " + describe(n));
  }
  if (n.size() != 2) {
    fail_at("fingers", "must list exactly 2 fingers, got " + std::to_string(n.size()));
  }
  for (std::size_t i = 0; i < 2; ++i) {
    out[i] = read_finger(SectionReader(n[i], "fingers[" + std::to_string(i) + "]", base_dir),
                         static_cast<int>(i));
  }
  if (out[0].name == out[1].name) {
    fail_at("fingers[1].name", "must differ from fingers[0].name, got \"" + out[1].name + "\"");
  }
  if (out[0].transport == FingerTransport::wsg_script &&
      out[1].transport == FingerTransport::wsg_script &&
      out[0].script_finger == out[1].script_finger) {
    fail_at("fingers[1].script_finger", "must differ from fingers[0].script_finger, got " +
                                            std::to_string(out[1].script_finger));
  }
}

void read_limits(SectionReader s, LimitsConfig& c) {
  s.number("max_grip_force", c.max_grip_force, 0.1, 80.0);        // the WSG 50's strongest grip
  s.number("joint_speed_limit", c.joint_speed_limit, 0.01, 1.7);  // below the iiwa 7's slowest axis
  s.number("max_force", c.max_force, 0.1, 200.0);
  s.number("max_torque", c.max_torque, 0.01, 20.0);
  s.finish();
}

void read_tool(SectionReader s, ToolConfig& c) {
  if (const YAML::Node n = s.take("R_f_g"); n.IsDefined()) {
    const std::string where = s.key_path("R_f_g");
    if (!n.IsSequence()) {
      fail_at(where, "must be a list of 9 numbers (row-major), got " + describe(n));
    }
    if (n.size() != 9) {
      fail_at(where, "must be a list of 9 numbers (row-major), got " + std::to_string(n.size()));
    }
    for (std::size_t i = 0; i < 9; ++i) {
      const auto v = n[i].IsScalar() ? parse_double(n[i].Scalar()) : std::nullopt;
      if (!v) {
        fail_at(where + "[" + std::to_string(i) + "]", "must be a number, got " + describe(n[i]));
      }
      c.R_f_g[i] = *v;
    }
    const auto& r = c.R_f_g;
    double worst = 0;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        double dot = 0;
        for (int k = 0; k < 3; ++k) {
          dot += r[static_cast<std::size_t>(3 * i + k)] * r[static_cast<std::size_t>(3 * j + k)];
        }
        worst = std::max(worst, std::abs(dot - (i == j ? 1.0 : 0.0)));
      }
    }
    // Hand-typed matrices carry 4 or 5 decimals; 1e-3 accepts those and nothing that is not a
    // rotation.
    if (worst > 1e-3) {
      fail_at(where, "must be a rotation matrix: R·Rᵀ differs from I by " + format_number(worst));
    }
    const double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                       r[2] * (r[3] * r[7] - r[4] * r[6]);
    if (det < 0) {
      fail_at(where, "must be a rotation matrix: determinant is " + format_number(det));
    }
  }
  s.number("d_offset", c.d_offset, -0.1, 0.1);
  s.finish();
}

// A fixed-length list of numbers, each in lo..hi ("explorer.grasp_offset[2]: must be ...").
template <std::size_t N>
void read_number_list(SectionReader& s, const std::string& key, std::array<double, N>& out, double lo,
                      double hi) {
  const YAML::Node n = s.take(key);
  if (!n.IsDefined()) {
    return;
  }
  const std::string where = s.key_path(key);
  if (!n.IsSequence() || n.size() != N) {
    fail_at(where, "must be a list of " + std::to_string(N) + " numbers, got " + describe(n));
  }
  for (std::size_t i = 0; i < N; ++i) {
    const auto v = n[i].IsScalar() ? parse_double(n[i].Scalar()) : std::nullopt;
    if (!v || !(*v >= lo && *v <= hi)) {
      fail_at(where + "[" + std::to_string(i) + "]",
              "must be " + format_number(lo) + ".." + format_number(hi) + ", got " + describe(n[i]));
    }
    out[i] = *v;
  }
}

void read_explorer(SectionReader s, ExplorerConfig& c, const LimitsConfig& limits) {
  if (const YAML::Node n = s.take("phases"); n.IsDefined()) {
    const std::string where = s.key_path("phases");
    if (!n.IsSequence() || n.size() == 0) {
      fail_at(where, "must be a non-empty list of phases, got " + describe(n));
    }
    c.phases.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string at = where + "[" + std::to_string(i) + "]";
      const Phase p = SectionReader::parse_enum(at, n[i], kPhases);
      if (std::find(c.phases.begin(), c.phases.end(), p) != c.phases.end()) {
        fail_at(at, "\"" + n[i].Scalar() + "\" is listed twice");
      }
      c.phases.push_back(p);
    }
  }
  s.number("contact_threshold", c.contact_threshold, 0.01, 5.0);
  const std::string max_name =
      "limits.max_grip_force (" + format_number(limits.max_grip_force) + ")";
  const std::string contact_name =
      s.key_path("contact_threshold") + " (" + format_number(c.contact_threshold) + ")";
  const std::array<std::pair<const char*, double*>, 3> grip_forces{
      {{"rotate_grip_force", &c.rotate_grip_force},
       {"slide_grip_force", &c.slide_grip_force},
       {"squeeze_max_force", &c.squeeze_max_force}}};
  for (const auto& [key, value] : grip_forces) {
    s.number(key, *value, 0.1, 80.0);
    if (*value > limits.max_grip_force) {
      fail_at(s.key_path(key), "must not exceed " + max_name + ", got " + format_number(*value));
    }
    if (*value <= c.contact_threshold) {
      fail_at(s.key_path(key), "must exceed " + contact_name + ", got " + format_number(*value));
    }
  }
  s.enumeration("on_abort", c.on_abort, kAbortActions);
  s.number("com_std_bound", c.com_std_bound, 1e-5, 0.1);
  s.number("approach_speed", c.approach_speed, 1e-4, 0.01);
  s.integer("pad_steps", c.pad_steps, 1, 50);
  s.number("pad_step", c.pad_step, 1e-5, 1e-3);
  s.integer("squeeze_steps", c.squeeze_steps, 1, 50);
  s.number("squeeze_step", c.squeeze_step, 1e-5, 2e-3);
  s.number("step_hold", c.step_hold, 0.05, 10.0);
  s.number("lift_height", c.lift_height, 0.01, 0.3);
  s.number("rotate_tilt_deg", c.rotate_tilt_deg, 5.0, 60.0);
  s.number("pose_hold", c.pose_hold, 0.1, 10.0);
  read_number_list(s, "grasp_offset", c.grasp_offset, -0.5, 0.5);
  if (const YAML::Node n = s.take("slide_speeds"); n.IsDefined()) {
    const std::string where = s.key_path("slide_speeds");
    if (!n.IsSequence() || n.size() == 0 || n.size() > 4) {
      fail_at(where, "must be a list of 1..4 speeds, got " + describe(n));
    }
    c.slide_speeds.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string at = where + "[" + std::to_string(i) + "]";
      const auto v = n[i].IsScalar() ? parse_double(n[i].Scalar()) : std::nullopt;
      if (!v || !(*v >= 1e-4 && *v <= 0.05)) {
        fail_at(at, "must be 0.0001..0.05 m/s, got " + describe(n[i]));
      }
      c.slide_speeds.push_back(*v);
    }
  }
  s.number("slide_time", c.slide_time, 0.1, 10.0);
  s.number("slide_hold", c.slide_hold, 0.1, 10.0);
  s.integer("max_finger_age_ms", c.max_finger_age_ms, 1, 1000);
  s.number("torsion_coefficient", c.torsion_coefficient, 1e-4, 0.05);
  if (s.has("pad_k")) {
    double k = 0.0;
    s.number("pad_k", k, 1.0, 1e12);
    c.pad_k = k;
  }
  s.number("pad_n", c.pad_n, 1.0, 3.0);
  s.finish();
}

void read_store(SectionReader s, StoreConfig& c) {
  s.path_value("database", c.database);
  s.path_value("capture_dir", c.capture_dir);
  s.boolean("capture", c.capture);
  s.integer("capture_max_bytes", c.capture_max_bytes, 1 << 20, 1LL << 40);
  s.finish();
}

// The model is loaded here as well as by palpad at start, so that --check-config (and a SIGHUP
// reload) refuses a missing, corrupt or other-version model file with the reason.
void read_recognition(SectionReader s, RecognitionConfig& c) {
  if (s.has("model")) {
    fs::path model;
    s.path_value("model", model, true);
    auto loaded = recognition::Recognizer::load(model.string());
    if (!loaded) {
      fail_at(s.key_path("model"), loaded.error().message);
    }
    c.model = model;
  }
  s.finish();
}

Config parse_root(const YAML::Node& root, const fs::path& base_dir) {
  if (!root.IsDefined() || root.IsNull()) {
    fail_at("configuration", "is empty");
  }
  Config c;
  SectionReader top(root, "", base_dir);
  if (top.has("version")) {
    int version = 1;
    top.integer("version", version, 1, 1);
  } else {
    top.take("version");
  }
  read_api(top.section("api"), c.api);
  read_logging(top.section("logging"), c.logging);
  read_realtime(top.section("realtime"), c.realtime);
  // Required sections are checked where they are read, so errors come in the order of the file.
  if (!top.has("fri")) {
    fail_at("fri", "required key missing");
  }
  read_fri(top.section("fri"), c.fri);
  if (!top.has("gripper")) {
    fail_at("gripper", "required key missing");
  }
  read_gripper(top.section("gripper"), c.gripper);
  read_fingers(top.take("fingers"), base_dir, c.fingers);
  read_limits(top.section("limits"), c.limits);
  read_tool(top.section("tool"), c.tool);
  read_explorer(top.section("explorer"), c.explorer, c.limits);
  read_store(top.section("store"), c.store);
  read_recognition(top.section("recognition"), c.recognition);
  top.finish();
  return c;
}

}  // namespace

Config parse_config(std::string_view yaml, const fs::path& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    throw ConfigError("line " + std::to_string(e.mark.line + 1) + ", column " +
                      std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  try {
    return parse_root(root, base_dir);
  } catch (const YAML::Exception& e) {
    // Not expected (every access is checked), but a yaml-cpp surprise must still name a place.
    throw ConfigError("line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

Config load_config(const fs::path& file) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(file, ec).lexically_normal();
  std::ifstream in(absolute, std::ios::binary);
  if (!in) {
    throw ConfigError(file.string() + ": cannot read: " + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  Config c = parse_config(text.str(), absolute.parent_path());
  c.source = absolute;
  return c;
}

std::string_view to_string(LogLevel v) {
  return name_of(v, kLogLevels);
}
std::string_view to_string(FriFraming v) {
  return name_of(v, kFramings);
}
std::string_view to_string(FriQuality v) {
  return name_of(v, kQualities);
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
std::string_view to_string(Phase v) {
  return name_of(v, kPhases);
}
std::string_view to_string(AbortAction v) {
  return name_of(v, kAbortActions);
}

std::string to_yaml(const Config& c) {
  YAML::Emitter out;
  auto num = [](double v) { return format_number(v); };
  auto str = [](std::string_view v) { return std::string(v); };
  char mode[8];
  std::snprintf(mode, sizeof mode, "0%03o", c.api.mode);
  out << YAML::BeginMap;
  out << YAML::Key << "version" << YAML::Value << 1;
  out << YAML::Key << "api" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "socket" << YAML::Value << c.api.socket.string();
  out << YAML::Key << "mode" << YAML::Value << std::string(mode);
  out << YAML::Key << "group" << YAML::Value << YAML::DoubleQuoted << c.api.group;
  out << YAML::Key << "max_line_bytes" << YAML::Value << c.api.max_line_bytes;
  out << YAML::Key << "max_clients" << YAML::Value << c.api.max_clients;
  out << YAML::Key << "client_write_buffer_bytes" << YAML::Value << c.api.client_write_buffer_bytes;
  out << YAML::EndMap;
  out << YAML::Key << "logging" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "level" << YAML::Value << str(to_string(c.logging.level));
  out << YAML::EndMap;
  out << YAML::Key << "realtime" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "priority" << YAML::Value;
  if (c.realtime.priority == 0) {
    out << "off";
  } else {
    out << c.realtime.priority;
  }
  out << YAML::Key << "mlockall" << YAML::Value << c.realtime.mlockall;
  out << YAML::EndMap;
  out << YAML::Key << "fri" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "local_address" << YAML::Value << c.fri.local_address;
  out << YAML::Key << "port" << YAML::Value << c.fri.port;
  out << YAML::Key << "controller_address" << YAML::Value << YAML::DoubleQuoted
      << c.fri.controller_address;
  out << YAML::Key << "send_period_ms" << YAML::Value << c.fri.send_period_ms;
  out << YAML::Key << "framing" << YAML::Value << YAML::DoubleQuoted
      << str(to_string(c.fri.framing));
  out << YAML::Key << "min_quality" << YAML::Value << str(to_string(c.fri.min_quality));
  out << YAML::Key << "late_margin_ms" << YAML::Value << num(c.fri.late_margin_ms);
  out << YAML::Key << "timeout_ms" << YAML::Value << c.fri.timeout_ms;
  out << YAML::EndMap;
  out << YAML::Key << "gripper" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "transport" << YAML::Value << str(to_string(c.gripper.transport));
  out << YAML::Key << "host" << YAML::Value << YAML::DoubleQuoted << c.gripper.host;
  out << YAML::Key << "port" << YAML::Value << c.gripper.port;
  out << YAML::Key << "local_port" << YAML::Value << c.gripper.local_port;
  out << YAML::Key << "device" << YAML::Value << YAML::DoubleQuoted << c.gripper.device;
  out << YAML::Key << "baud" << YAML::Value << c.gripper.baud;
  out << YAML::Key << "can" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "interface" << YAML::Value << c.gripper.can.interface;
  out << YAML::Key << "tx_id" << YAML::Value << c.gripper.can.tx_id;
  out << YAML::Key << "rx_id" << YAML::Value;
  if (c.gripper.can.rx_id) {
    out << *c.gripper.can.rx_id;
  } else {
    out << YAML::Null;
  }
  out << YAML::EndMap;
  out << YAML::Key << "timeout_ms" << YAML::Value << c.gripper.timeout_ms;
  out << YAML::Key << "auto_update_period_ms" << YAML::Value << c.gripper.auto_update_period_ms;
  out << YAML::Key << "force_limit" << YAML::Value << num(c.gripper.force_limit);
  out << YAML::EndMap;
  out << YAML::Key << "fingers" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : c.fingers) {
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << f.name;
    out << YAML::Key << "transport" << YAML::Value << str(to_string(f.transport));
    out << YAML::Key << "device" << YAML::Value << YAML::DoubleQuoted << f.device;
    out << YAML::Key << "baud" << YAML::Value << f.baud;
    out << YAML::Key << "host" << YAML::Value << YAML::DoubleQuoted << f.host;
    if (f.port != 0) {
      out << YAML::Key << "port" << YAML::Value << f.port;
    }
    out << YAML::Key << "script_finger" << YAML::Value << f.script_finger;
    out << YAML::Key << "calibration" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "model" << YAML::Value << str(to_string(f.calibration_model));
    out << YAML::Key << "file" << YAML::Value << f.calibration_file.string();
    out << YAML::EndMap;
    out << YAML::Key << "timeout_ms" << YAML::Value << f.timeout_ms;
    out << YAML::Key << "fault_time_ms" << YAML::Value << f.fault_time_ms;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "limits" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "max_grip_force" << YAML::Value << num(c.limits.max_grip_force);
  out << YAML::Key << "joint_speed_limit" << YAML::Value << num(c.limits.joint_speed_limit);
  out << YAML::Key << "max_force" << YAML::Value << num(c.limits.max_force);
  out << YAML::Key << "max_torque" << YAML::Value << num(c.limits.max_torque);
  out << YAML::EndMap;
  out << YAML::Key << "tool" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "R_f_g" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double v : c.tool.R_f_g) {
    out << num(v);
  }
  out << YAML::EndSeq;
  out << YAML::Key << "d_offset" << YAML::Value << num(c.tool.d_offset);
  out << YAML::EndMap;
  out << YAML::Key << "explorer" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "phases" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (Phase p : c.explorer.phases) {
    out << str(to_string(p));
  }
  out << YAML::EndSeq;
  out << YAML::Key << "contact_threshold" << YAML::Value << num(c.explorer.contact_threshold);
  out << YAML::Key << "rotate_grip_force" << YAML::Value << num(c.explorer.rotate_grip_force);
  out << YAML::Key << "slide_grip_force" << YAML::Value << num(c.explorer.slide_grip_force);
  out << YAML::Key << "squeeze_max_force" << YAML::Value << num(c.explorer.squeeze_max_force);
  out << YAML::Key << "on_abort" << YAML::Value << str(to_string(c.explorer.on_abort));
  out << YAML::Key << "com_std_bound" << YAML::Value << num(c.explorer.com_std_bound);
  const ExplorerConfig& x = c.explorer;
  out << YAML::Key << "approach_speed" << YAML::Value << num(x.approach_speed);
  out << YAML::Key << "pad_steps" << YAML::Value << x.pad_steps;
  out << YAML::Key << "pad_step" << YAML::Value << num(x.pad_step);
  out << YAML::Key << "squeeze_steps" << YAML::Value << x.squeeze_steps;
  out << YAML::Key << "squeeze_step" << YAML::Value << num(x.squeeze_step);
  out << YAML::Key << "step_hold" << YAML::Value << num(x.step_hold);
  out << YAML::Key << "lift_height" << YAML::Value << num(x.lift_height);
  out << YAML::Key << "rotate_tilt_deg" << YAML::Value << num(x.rotate_tilt_deg);
  out << YAML::Key << "pose_hold" << YAML::Value << num(x.pose_hold);
  out << YAML::Key << "grasp_offset" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double v : x.grasp_offset) {
    out << num(v);
  }
  out << YAML::EndSeq;
  out << YAML::Key << "slide_speeds" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double v : x.slide_speeds) {
    out << num(v);
  }
  out << YAML::EndSeq;
  out << YAML::Key << "slide_time" << YAML::Value << num(x.slide_time);
  out << YAML::Key << "slide_hold" << YAML::Value << num(x.slide_hold);
  out << YAML::Key << "max_finger_age_ms" << YAML::Value << x.max_finger_age_ms;
  out << YAML::Key << "torsion_coefficient" << YAML::Value << num(x.torsion_coefficient);
  if (x.pad_k) {
    out << YAML::Key << "pad_k" << YAML::Value << num(*x.pad_k);
  }
  out << YAML::Key << "pad_n" << YAML::Value << num(x.pad_n);
  out << YAML::EndMap;
  out << YAML::Key << "store" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "database" << YAML::Value << c.store.database.string();
  out << YAML::Key << "capture_dir" << YAML::Value << c.store.capture_dir.string();
  out << YAML::Key << "capture" << YAML::Value << c.store.capture;
  out << YAML::Key << "capture_max_bytes" << YAML::Value << c.store.capture_max_bytes;
  out << YAML::EndMap;
  if (c.recognition.model) {
    out << YAML::Key << "recognition" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "model" << YAML::Value << c.recognition.model->string();
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace palpa::daemon
