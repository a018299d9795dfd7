// The configuration schema: every key, its type, its range, its default (the structs of
// config.hpp) and how it is written, as rows of the key table (key_table.hpp). This file holds the
// top level and palpad's own sections; device_keys.cpp the devices' (fri, gripper, fingers).
// docs/configuration.md describes the same keys.
#include "config/keys.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <limits>
#include <numbers>
#include <system_error>

#include "config/checks.hpp"
#include "config/device_keys.hpp"
#include "robot/kinematics.hpp"

namespace palpa::daemon::config_schema {
namespace {

namespace fs = std::filesystem;
using palpa::Phase;

// The phases by their one list of names (common/palpa/phase.hpp), in the enumeration's order.
const Names<Phase, 5>& phase_names() {
  static const Names<Phase, 5> names = [] {
    Names<Phase, 5> n{};
    for (std::size_t i = 0; i < kAllPhases.size(); ++i) {
      n[i] = {phase_name(kAllPhases[i]), kAllPhases[i]};
    }
    return n;
  }();
  return names;
}

void write_numbers(YAML::Emitter& out, const auto& values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double v : values) {
    out << format_number(v);
  }
  out << YAML::EndSeq;
}

// A fixed-length list of numbers, each in lo..hi ("explorer.grasp_offset[2]: must be ...").
template <class S, std::size_t N>
Key<S> number_list(const char* name, std::array<double, N> S::*m, double lo, double hi) {
  return custom<S>(
      name,
      [=](SectionReader& s, S& c, const ReadContext&) {
        const YAML::Node n = s.take(name);
        if (!n.IsDefined()) {
          return;
        }
        const std::string where = s.key_path(name);
        if (!n.IsSequence() || n.size() != N) {
          fail_at(where, "must be a list of " + std::to_string(N) + " numbers, got " + describe(n));
        }
        for (std::size_t i = 0; i < N; ++i) {
          // NaN unless it parses, so that one range check refuses both. (Not an optional read
          // after the check: GCC 12 at -O1, the tsan preset, calls that maybe-uninitialized.)
          double v = std::numeric_limits<double>::quiet_NaN();
          if (n[i].IsScalar()) {
            if (const auto parsed = parse_double(n[i].Scalar())) {
              v = *parsed;
            }
          }
          if (!(v >= lo && v <= hi)) {
            fail_at(where + "[" + std::to_string(i) + "]", "must be " + format_number(lo) + ".." +
                                                               format_number(hi) + ", got " +
                                                               describe(n[i]));
          }
          (c.*m)[i] = v;
        }
      },
      [=](YAML::Emitter& out, const S& c) { write_numbers(out, c.*m); });
}

const Keys<ApiConfig>& api_keys() {
  static const Keys<ApiConfig> keys{
      path("socket", &ApiConfig::socket)
          .then([](const SectionReader& s, ApiConfig& c, const ReadContext&) {
            check_socket_path(s.key_path("socket"), c.socket);
          }),
      custom<ApiConfig>(
          "mode",
          [](SectionReader& s, ApiConfig& c, const ReadContext&) {
            const YAML::Node n = s.take("mode");
            if (!n.IsDefined()) {
              return;
            }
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
          },
          [](YAML::Emitter& out, const ApiConfig& c) {
            char mode[8];
            std::snprintf(mode, sizeof mode, "0%03o", c.mode);
            out << std::string(mode);
          }),
      text("group", &ApiConfig::group, Quote::kDouble),
      integer("max_line_bytes", &ApiConfig::max_line_bytes, 256, 16 << 20),
      integer("max_clients", &ApiConfig::max_clients, 1, 4096),
      integer("client_write_buffer_bytes", &ApiConfig::client_write_buffer_bytes, 4096, 1 << 30),
      text("operator_group", &ApiConfig::operator_group, Quote::kDouble),
      integer("max_answer_bytes", &ApiConfig::max_answer_bytes, 4096, 1 << 30),
      integer("max_batch", &ApiConfig::max_batch, 1, 4096),
      integer("idle_timeout_s", &ApiConfig::idle_timeout_s, 0, 604800),  // a week
  };
  return keys;
}

const Keys<LoggingConfig>& logging_keys() {
  static const Keys<LoggingConfig> keys{enumeration("level", &LoggingConfig::level, kLogLevels)};
  return keys;
}

const Keys<RealtimeConfig>& realtime_keys() {
  static const Keys<RealtimeConfig> keys{
      custom<RealtimeConfig>(
          "priority",
          [](SectionReader& s, RealtimeConfig& c, const ReadContext&) {
            const YAML::Node n = s.take("priority");
            if (!n.IsDefined()) {
              return;
            }
            const std::string text = n.IsScalar() ? n.Scalar() : std::string();
            if (text == "off" || text == "false" || text == "no") {
              c.priority = 0;
              return;
            }
            const auto v = n.IsScalar() ? parse_integer(text) : std::nullopt;
            if (!v || *v < 1 || *v > 99) {
              fail_at(s.key_path("priority"),
                      "must be 1..99 or off, got " + (v ? std::to_string(*v) : describe(n)));
            }
            c.priority = static_cast<int>(*v);
          },
          [](YAML::Emitter& out, const RealtimeConfig& c) {
            if (c.priority == 0) {
              out << "off";
            } else {
              out << c.priority;
            }
          }),
      boolean("mlockall", &RealtimeConfig::mlockall),
  };
  return keys;
}

// limits.joint_speed_limit: one number for every joint, or seven (A1…A7), each 0.01 rad/s up to
// the joint's rated speed (robot/kinematics.hpp). Written back as one number when all are equal.
Key<LimitsConfig> joint_speed_limit() {
  constexpr const char* kName = "joint_speed_limit";
  return custom<LimitsConfig>(
      kName,
      [](SectionReader& s, LimitsConfig& c, const ReadContext&) {
        const YAML::Node n = s.take(kName);
        if (!n.IsDefined()) {
          return;
        }
        const std::string where = s.key_path(kName);
        const std::size_t count = c.joint_speed_limit.size();
        if (!n.IsScalar() && !(n.IsSequence() && n.size() == count)) {
          fail_at(where,
                  "must be a number or a list of 7 numbers (rad/s), got " +
                      (n.IsSequence() ? "a list of " + std::to_string(n.size()) : describe(n)));
        }
        for (std::size_t i = 0; i < count; ++i) {
          const YAML::Node v = n.IsScalar() ? n : n[i];
          const auto speed = v.IsScalar() ? parse_double(v.Scalar()) : std::nullopt;
          const double rated = estimation::kRatedJointSpeedDegPerS[i] * std::numbers::pi / 180.0;
          const std::string at = n.IsScalar() ? where : where + "[" + std::to_string(i) + "]";
          const double value = speed.value_or(0.0);
          if (!speed || !(value >= 0.01 && value <= rated)) {
            char range[64];
            std::snprintf(range, sizeof range, "0.01..%.3f rad/s (A%zu's rated %g deg/s)", rated,
                          i + 1, estimation::kRatedJointSpeedDegPerS[i]);
            fail_at(at, std::string("must be ") + range + ", got " +
                            (v.IsScalar() ? v.Scalar() : describe(v)));
          }
          c.joint_speed_limit[i] = value;
        }
      },
      [](YAML::Emitter& out, const LimitsConfig& c) {
        const auto& v = c.joint_speed_limit;
        if (std::all_of(v.begin(), v.end(), [&](double x) { return x == v[0]; })) {
          out << format_number(v[0]);
        } else {
          write_numbers(out, v);
        }
      });
}

const Keys<LimitsConfig>& limits_keys() {
  static const Keys<LimitsConfig> keys{
      number("max_grip_force", &LimitsConfig::max_grip_force, 0.1,
             80.0),  // the WSG 50's strongest grip
      joint_speed_limit(),
      number("joint_limit_margin_deg", &LimitsConfig::joint_limit_margin_deg, 0.0, 30.0),
      number("max_force", &LimitsConfig::max_force, 0.1, 200.0),
      number("max_torque", &LimitsConfig::max_torque, 0.01, 20.0),
  };
  return keys;
}

const Keys<ToolConfig>& tool_keys() {
  static const Keys<ToolConfig> keys{
      custom<ToolConfig>(
          "R_f_g",
          [](SectionReader& s, ToolConfig& c, const ReadContext&) {
            const YAML::Node n = s.take("R_f_g");
            if (!n.IsDefined()) {
              return;
            }
            const std::string where = s.key_path("R_f_g");
            if (!n.IsSequence()) {
              fail_at(where, "must be a list of 9 numbers (row-major), got " + describe(n));
            }
            if (n.size() != 9) {
              fail_at(where,
                      "must be a list of 9 numbers (row-major), got " + std::to_string(n.size()));
            }
            for (std::size_t i = 0; i < 9; ++i) {
              const auto v = n[i].IsScalar() ? parse_double(n[i].Scalar()) : std::nullopt;
              if (!v) {
                fail_at(where + "[" + std::to_string(i) + "]",
                        "must be a number, got " + describe(n[i]));
              }
              c.R_f_g[i] = *v;
            }
            check_rotation(where, c.R_f_g);
          },
          [](YAML::Emitter& out, const ToolConfig& c) { write_numbers(out, c.R_f_g); }),
      number("d_offset", &ToolConfig::d_offset, -0.1, 0.1),
  };
  return keys;
}

// A grip force of the explorer: at most limits.max_grip_force, above the contact threshold.
Key<ExplorerConfig> grip_force(const char* name, double ExplorerConfig::*m) {
  return number(name, m, 0.1, 80.0)
      .then([name, m](const SectionReader& s, ExplorerConfig& c, const ReadContext& ctx) {
        const double max = ctx.root.limits.max_grip_force;
        if (c.*m > max) {
          fail_at(s.key_path(name), "must not exceed limits.max_grip_force (" + format_number(max) +
                                        "), got " + format_number(c.*m));
        }
        if (c.*m <= c.contact_threshold) {
          fail_at(s.key_path(name), "must exceed " + s.key_path("contact_threshold") + " (" +
                                        format_number(c.contact_threshold) + "), got " +
                                        format_number(c.*m));
        }
      });
}

const Keys<ExplorerConfig>& explorer_keys() {
  using X = ExplorerConfig;
  static const Keys<X> keys{
      custom<X>(
          "phases",
          [](SectionReader& s, X& c, const ReadContext&) {
            const YAML::Node n = s.take("phases");
            if (!n.IsDefined()) {
              return;
            }
            const std::string where = s.key_path("phases");
            if (!n.IsSequence() || n.size() == 0) {
              fail_at(where, "must be a non-empty list of phases, got " + describe(n));
            }
            c.phases.clear();
            for (std::size_t i = 0; i < n.size(); ++i) {
              const std::string at = where + "[" + std::to_string(i) + "]";
              const Phase p = parse_enum(at, n[i], phase_names());
              if (std::find(c.phases.begin(), c.phases.end(), p) != c.phases.end()) {
                fail_at(at, "\"" + n[i].Scalar() + "\" is listed twice");
              }
              c.phases.push_back(p);
            }
          },
          [](YAML::Emitter& out, const X& c) {
            out << YAML::Flow << YAML::BeginSeq;
            for (Phase p : c.phases) {
              out << std::string(phase_name(p));
            }
            out << YAML::EndSeq;
          }),
      number("contact_threshold", &X::contact_threshold, 0.01, 5.0),
      grip_force("rotate_grip_force", &X::rotate_grip_force),
      custom<X>(
          "rotate_grip_max",
          [](SectionReader& s, X& c, const ReadContext& ctx) {
            if (!s.has("rotate_grip_max")) {
              s.take("rotate_grip_max");
              return;
            }
            double v = 0.0;
            s.number("rotate_grip_max", v, 0.1, 80.0);
            const std::string where = s.key_path("rotate_grip_max");
            const double max = ctx.root.limits.max_grip_force;
            if (v > max) {
              fail_at(where, "must not exceed limits.max_grip_force (" + format_number(max) +
                                 "), got " + format_number(v));
            }
            if (v < c.rotate_grip_force) {
              fail_at(where, "must not be below " + s.key_path("rotate_grip_force") + " (" +
                                 format_number(c.rotate_grip_force) + "), got " + format_number(v));
            }
            c.rotate_grip_max = v;
          },
          [](YAML::Emitter& out, const X& c) { out << format_number(*c.rotate_grip_max); })
          .written_if([](const X& c) { return c.rotate_grip_max.has_value(); }),
      // Below the slip check's 0.9 of the torsional friction (daemon/explorer/options.hpp), with
      // room for the moment's noise and the carried object's inertia.
      number("torsion_margin", &X::torsion_margin, 0.1, 0.85),
      number("com_hang_bound", &X::com_hang_bound, 0.0, 0.2),
      grip_force("slide_grip_force", &X::slide_grip_force),
      grip_force("squeeze_max_force", &X::squeeze_max_force),
      enumeration("on_abort", &X::on_abort, kAbortActions),
      number("open_width", &X::open_width, 0.005, 0.110),  // the WSG 50's stroke, protocols.md §1
      number("com_std_bound", &X::com_std_bound, 1e-5, 0.1),
      number("approach_speed", &X::approach_speed, 1e-4, 0.01),
      integer("pad_steps", &X::pad_steps, 1, 50),
      number("pad_step", &X::pad_step, 1e-5, 1e-3),
      integer("squeeze_steps", &X::squeeze_steps, 1, 50),
      number("squeeze_step", &X::squeeze_step, 1e-5, 2e-3),
      number("step_hold", &X::step_hold, 0.05, 10.0),
      number("lift_height", &X::lift_height, 0.01, 0.3),
      number("rotate_tilt_deg", &X::rotate_tilt_deg, 5.0, 60.0),
      enumeration("rotate_poses", &X::rotate_poses, kRotatePoses),
      number("pose_hold", &X::pose_hold, 0.1, 10.0),
      number_list("grasp_offset", &X::grasp_offset, -0.5, 0.5),
      custom<X>(
          "slide_speeds",
          [](SectionReader& s, X& c, const ReadContext&) {
            const YAML::Node n = s.take("slide_speeds");
            if (!n.IsDefined()) {
              return;
            }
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
          },
          [](YAML::Emitter& out, const X& c) { write_numbers(out, c.slide_speeds); }),
      number("slide_time", &X::slide_time, 0.1, 10.0),
      number("slide_hold", &X::slide_hold, 0.1, 10.0),
      integer("max_finger_age_ms", &X::max_finger_age_ms, 1, 1000),
      integer("cell_wait_ms", &X::cell_wait_ms, 0, 600000),
      number("torsion_coefficient", &X::torsion_coefficient, 1e-4, 0.05),
      custom<X>(
          "pad_k",
          [](SectionReader& s, X& c, const ReadContext&) {
            if (s.has("pad_k")) {
              double k = 0.0;
              s.number("pad_k", k, 1.0, 1e12);
              c.pad_k = k;
            } else {
              s.take("pad_k");
            }
          },
          [](YAML::Emitter& out, const X& c) { out << format_number(*c.pad_k); })
          .written_if([](const X& c) { return c.pad_k.has_value(); }),
      number("pad_n", &X::pad_n, 1.0, 3.0),
      number("pad_k_rel_std", &X::pad_k_rel_std, 0.0, 1.0),
  };
  return keys;
}

const Keys<StoreConfig>& store_keys() {
  static const Keys<StoreConfig> keys{
      path("database", &StoreConfig::database),
      path("capture_dir", &StoreConfig::capture_dir),
      boolean("capture", &StoreConfig::capture),
      integer("capture_max_bytes", &StoreConfig::capture_max_bytes, 1 << 20, 1LL << 40),
  };
  return keys;
}

// The model file is checked here (it exists and can be read), not loaded: palpad loads it once, in
// the run finisher (daemon/exploration/run_finisher.cpp), and --check-config asks the same loader
// (daemon/recognition_model.hpp).
const Keys<RecognitionConfig>& recognition_keys() {
  static const Keys<RecognitionConfig> keys{custom<RecognitionConfig>(
      "model",
      [](SectionReader& s, RecognitionConfig& c, const ReadContext& ctx) {
        if (!s.has("model")) {
          s.take("model");
          return;
        }
        fs::path model;
        s.path_value("model", model, true);
        if (ctx.model_file == ModelFile::kMustExist) {
          check_model_file(s.key_path("model"), model);
        }
        c.model = model;
      },
      [](YAML::Emitter& out, const RecognitionConfig& c) { out << c.model->string(); })};
  return keys;
}

}  // namespace

const Keys<Config>& config_keys() {
  static const Keys<Config> keys{
      custom<Config>(
          "version",
          [](SectionReader& s, Config&, const ReadContext&) {
            int version = 1;
            s.integer("version", version, 1, 1);
          },
          [](YAML::Emitter& out, const Config&) { out << 1; }),
      section("api", &Config::api, api_keys()),
      section("logging", &Config::logging, logging_keys()),
      section("realtime", &Config::realtime, realtime_keys()),
      section("fri", &Config::fri, fri_keys(), Need::kRequired),
      section("gripper", &Config::gripper, gripper_keys(), Need::kRequired),
      custom<Config>("fingers", read_fingers, write_fingers),
      section("limits", &Config::limits, limits_keys()),
      section("tool", &Config::tool, tool_keys()),
      section("explorer", &Config::explorer, explorer_keys()),
      section("store", &Config::store, store_keys()),
      section("recognition", &Config::recognition, recognition_keys())
          .written_if([](const Config& c) { return c.recognition.model.has_value(); }),
  };
  return keys;
}

}  // namespace palpa::daemon::config_schema
