// The key table's rows of the cell's devices: the FRI connection, the gripper (with its CAN
// options) and the two fingertip sensors (protocols.md §1, §2, §3). keys.cpp holds the rest.
#include "config/device_keys.hpp"

#include "config/checks.hpp"
#include "config/keys.hpp"

namespace palpa::daemon::config_schema {

const Keys<FriConfig>& fri_keys() {
  static const Keys<FriConfig> keys{
      text("local_address", &FriConfig::local_address)
          .then([](const SectionReader& s, FriConfig& c, const ReadContext&) {
            check_ip_address(s.key_path("local_address"), c.local_address);
          }),
      integer("port", &FriConfig::port, 1, 65535),
      text("controller_address", &FriConfig::controller_address, Quote::kDouble)
          .then([](const SectionReader& s, FriConfig& c, const ReadContext&) {
            if (!c.controller_address.empty()) {
              check_ip_address(s.key_path("controller_address"), c.controller_address);
            }
          }),
      custom<FriConfig>(
          "controller_port",
          [](SectionReader& s, FriConfig& c, const ReadContext&) {
            if (s.has("controller_port")) {
              std::uint16_t port = 0;
              s.integer("controller_port", port, 1, 65535);
              c.controller_port = port;
            } else {
              s.take("controller_port");
            }
          },
          [](YAML::Emitter& out, const FriConfig& c) {
            if (c.controller_port) {
              out << *c.controller_port;
            } else {
              out << YAML::Null;
            }
          }),
      integer("send_period_ms", &FriConfig::send_period_ms, 1, 100, Need::kRequired),
      integer("receive_multiplier", &FriConfig::receive_multiplier, 1, 100),
      enumeration("framing", &FriConfig::framing, kFramings, Need::kOptional, Quote::kDouble),
      enumeration("min_quality", &FriConfig::min_quality, kQualities),
      number("late_margin_ms", &FriConfig::late_margin_ms, 0.01, 100.0)
          .then([](const SectionReader& s, FriConfig& c, const ReadContext&) {
            if (c.late_margin_ms >= c.send_period_ms) {
              fail_at(s.key_path("late_margin_ms"),
                      "must be less than fri.send_period_ms (" + std::to_string(c.send_period_ms) +
                          "), got " + format_number(c.late_margin_ms));
            }
          }),
      integer("timeout_ms", &FriConfig::timeout_ms, 1, 10000)
          .then([](const SectionReader& s, FriConfig& c, const ReadContext&) {
            if (c.timeout_ms < c.send_period_ms) {
              fail_at(s.key_path("timeout_ms"), "must be at least fri.send_period_ms (" +
                                                    std::to_string(c.send_period_ms) + "), got " +
                                                    std::to_string(c.timeout_ms));
            }
          }),
  };
  return keys;
}

const Keys<CanConfig>& can_keys() {
  static const Keys<CanConfig> keys{
      text("interface", &CanConfig::interface)
          .then([](const SectionReader& s, CanConfig& c, const ReadContext&) {
            if (c.interface.empty() || c.interface.size() >= 16) {  // IFNAMSIZ
              fail_at(s.key_path("interface"),
                      "must be a network interface name, got \"" + c.interface + "\"");
            }
          }),
      integer("tx_id", &CanConfig::tx_id, 0, 0x7FF),
      custom<CanConfig>(
          "rx_id",
          [](SectionReader& s, CanConfig& c, const ReadContext&) {
            if (s.has("rx_id")) {
              std::uint32_t rx = 0;
              s.integer("rx_id", rx, 0, 0x7FF);
              c.rx_id = rx;
            } else {
              s.take("rx_id");
            }
          },
          [](YAML::Emitter& out, const CanConfig& c) {
            if (c.rx_id) {
              out << *c.rx_id;
            } else {
              out << YAML::Null;
            }
          }),
  };
  return keys;
}

namespace {

// An optional opening width in m within the WSG 50's 110 mm stroke (protocols.md §1.7, 0x53);
// written only when set.
Key<GripperConfig> optional_width(const char* name, std::optional<double> GripperConfig::*m) {
  return custom<GripperConfig>(
             name,
             [=](SectionReader& s, GripperConfig& c, const ReadContext&) {
               if (s.has(name)) {
                 double v = 0;
                 s.number(name, v, 0.0, 0.110);
                 c.*m = v;
               } else {
                 s.take(name);
               }
             },
             [=](YAML::Emitter& out, const GripperConfig& c) { out << format_number(*(c.*m)); })
      .written_if([=](const GripperConfig& c) { return (c.*m).has_value(); });
}

}  // namespace

const Keys<GripperConfig>& gripper_keys() {
  static const Keys<GripperConfig> keys{
      enumeration("transport", &GripperConfig::transport, kGripperTransports)
          .then([](const SectionReader&, GripperConfig& c, const ReadContext&) {
            if (c.transport == GripperTransport::kUdp) {
              c.port = 1500;  // the UDP example launch's gripper port (protocols.md §1.1)
            }
          }),
      text("host", &GripperConfig::host, Quote::kDouble)
          .then([](const SectionReader& s, GripperConfig& c, const ReadContext&) {
            const bool networked =
                c.transport == GripperTransport::kTcp || c.transport == GripperTransport::kUdp;
            if (networked && c.host.empty()) {
              fail_at(s.key_path("host"),
                      "required for transport " +
                          std::string(name_of(c.transport, kGripperTransports)));
            }
          }),
      integer("port", &GripperConfig::port, 1, 65535),
      integer("local_port", &GripperConfig::local_port, 1, 65535),
      text("device", &GripperConfig::device, Quote::kDouble)
          .then([](const SectionReader& s, GripperConfig& c, const ReadContext&) {
            if (c.transport == GripperTransport::kSerial && c.device.empty()) {
              fail_at(s.key_path("device"), "required for transport serial");
            }
          }),
      integer("baud", &GripperConfig::baud, 1, 4000000)
          .then([](const SectionReader& s, GripperConfig& c, const ReadContext&) {
            check_baud(s.key_path("baud"), c.baud, kGripperBauds);
          }),
      section("can", &GripperConfig::can, can_keys()),
      integer("timeout_ms", &GripperConfig::timeout_ms, 10, 60000),
      integer("auto_update_period_ms", &GripperConfig::auto_update_period_ms, 0, 65535),
      number("force_limit", &GripperConfig::force_limit, 5.0, 80.0),
      optional_width("soft_limit_minus", &GripperConfig::soft_limit_minus),
      optional_width("soft_limit_plus", &GripperConfig::soft_limit_plus)
          .then([](const SectionReader& s, GripperConfig& c, const ReadContext&) {
            if (c.soft_limit_minus.has_value() != c.soft_limit_plus.has_value()) {
              fail_at(s.key_path(c.soft_limit_minus ? "soft_limit_plus" : "soft_limit_minus"),
                      std::string("required with gripper.") +
                          (c.soft_limit_minus ? "soft_limit_minus" : "soft_limit_plus"));
            }
            if (c.soft_limit_minus && !(*c.soft_limit_minus < *c.soft_limit_plus)) {
              fail_at(s.key_path("soft_limit_plus"),
                      "must be greater than gripper.soft_limit_minus (" +
                          format_number(*c.soft_limit_minus) + "), got " +
                          format_number(*c.soft_limit_plus));
            }
          }),
  };
  return keys;
}

const Keys<FingerConfig>& calibration_keys() {
  static const Keys<FingerConfig> keys{
      enumeration("model", &FingerConfig::calibration_model, kCalibrationModels),
      path("file", &FingerConfig::calibration_file, Need::kRequired),
  };
  return keys;
}

// One finger; its defaults that depend on its place (name, script_finger) are set by the list.
const Keys<FingerConfig>& finger_keys() {
  static const Keys<FingerConfig> keys{
      text("name", &FingerConfig::name)
          .then([](const SectionReader& s, FingerConfig& c, const ReadContext&) {
            if (c.name.empty()) {
              fail_at(s.key_path("name"), "must not be empty");
            }
          }),
      enumeration("transport", &FingerConfig::transport, kFingerTransports, Need::kRequired),
      text("device", &FingerConfig::device, Quote::kDouble)
          .then([](const SectionReader& s, FingerConfig& c, const ReadContext&) {
            if (c.transport == FingerTransport::kSerial && c.device.empty()) {
              fail_at(s.key_path("device"), "required for transport serial");
            }
          }),
      integer("baud", &FingerConfig::baud, 1, 4000000)
          .then([](const SectionReader& s, FingerConfig& c, const ReadContext&) {
            check_baud(s.key_path("baud"), c.baud, kFingerBauds);
          }),
      text("host", &FingerConfig::host, Quote::kDouble)
          .then([](const SectionReader& s, FingerConfig& c, const ReadContext&) {
            if (c.transport == FingerTransport::kTcp && c.host.empty()) {
              fail_at(s.key_path("host"), "required for transport tcp");
            }
            if (c.transport == FingerTransport::kTcp && !s.has("port")) {
              fail_at(s.key_path("port"), "required for transport tcp");
            }
          }),
      integer("port", &FingerConfig::port, 1, 65535).written_if([](const FingerConfig& c) {
        return c.port != 0;
      }),
      integer("script_finger", &FingerConfig::script_finger, 0, 1),
      nested("calibration", calibration_keys(), Need::kRequired),
      integer("timeout_ms", &FingerConfig::timeout_ms, 1, 10000),
      integer("fault_time_ms", &FingerConfig::fault_time_ms, 1, 60000)
          .then([](const SectionReader& s, FingerConfig& c, const ReadContext&) {
            if (c.fault_time_ms < c.timeout_ms) {
              fail_at(s.key_path("fault_time_ms"), "must be at least " + s.key_path("timeout_ms") +
                                                       " (" + std::to_string(c.timeout_ms) +
                                                       "), got " + std::to_string(c.fault_time_ms));
            }
          }),
  };
  return keys;
}

void read_fingers(SectionReader& top, Config& config, const ReadContext& ctx) {
  const YAML::Node n = top.take("fingers");
  auto& out = config.fingers;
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
    FingerConfig f;
    f.name = "finger" + std::to_string(i + 1);
    f.script_finger = static_cast<int>(i);
    SectionReader s(n[i], "fingers[" + std::to_string(i) + "]", top.base_dir());
    read_keys(s, f, finger_keys(), ctx);
    out[i] = std::move(f);
  }
  if (out[0].name == out[1].name) {
    fail_at("fingers[1].name", "must differ from fingers[0].name, got \"" + out[1].name + "\"");
  }
  if (out[0].transport == FingerTransport::kWsgScript &&
      out[1].transport == FingerTransport::kWsgScript &&
      out[0].script_finger == out[1].script_finger) {
    fail_at("fingers[1].script_finger", "must differ from fingers[0].script_finger, got " +
                                            std::to_string(out[1].script_finger));
  }
}

void write_fingers(YAML::Emitter& out, const Config& c) {
  out << YAML::BeginSeq;
  for (const auto& f : c.fingers) {
    write_keys(out, f, finger_keys());
  }
  out << YAML::EndSeq;
}

}  // namespace palpa::daemon::config_schema
