// The device sessions' options from palpad's configuration (session_options.hpp).
#include "daemon/cell/session_options.hpp"

#include <numbers>
#include <string>

#include "capture/format.hpp"
#include "drivers/transport/ip_address.hpp"

namespace palpa::daemon {

namespace {

asio::ip::address parse_address(const std::string& text, const char* key) {
  const auto address = transport::parse_ip_address(text);
  if (!address) {
    throw ConfigError(std::string(key) + ": not a numeric IP address: \"" + text + "\"");
  }
  return *address;
}

fri::Version fri_version(FriFraming framing) {
  return framing == FriFraming::kV2_7 ? fri::Version::k2_7 : fri::Version::k1;
}

capture::Endpoint endpoint(const std::string& host, std::uint16_t port) {
  capture::Endpoint e;
  if (auto a = capture::parse_ipv4(host)) {
    e.address = *a;
  }
  e.port = port;
  return e;
}

}  // namespace

fri::ClientConfig fri_client_config(const Config& config) {
  fri::ClientConfig c;
  c.local = asio::ip::udp::endpoint(parse_address(config.fri.local_address, "fri.local_address"),
                                    config.fri.port);
  if (!config.fri.controller_address.empty()) {
    c.controller_address = parse_address(config.fri.controller_address, "fri.controller_address");
  }
  c.controller_port = config.fri.controller_port;
  c.version = fri_version(config.fri.framing);
  c.send_period_ms = static_cast<std::uint32_t>(config.fri.send_period_ms);
  c.receive_multiplier = static_cast<std::uint32_t>(config.fri.receive_multiplier);
  // The guard's joint limits: limits.joint_limit_margin_deg inside the iiwa 7's (kinematics.hpp).
  const double margin = config.limits.joint_limit_margin_deg * std::numbers::pi / 180.0;
  for (std::size_t i = 0; i < fri::kJointCount; ++i) {
    c.guard.upper_limit[i] -= margin;
    c.guard.lower_limit[i] += margin;
    c.guard.max_joint_speed[i] = config.limits.joint_speed_limit[i];
  }
  // fri.late_margin_ms is absolute; the session counts lateness as a fraction of the send period.
  c.late_margin = config.fri.late_margin_ms / static_cast<double>(config.fri.send_period_ms);
  const auto& r = config.tool.R_f_g;
  c.rotation_flange_grasp << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
  return c;
}

wsg50::SessionConfig gripper_session_config(const Config& config) {
  const GripperConfig& g = config.gripper;
  wsg50::SessionConfig c;
  switch (g.transport) {
    case GripperTransport::kTcp:
      c.transport = transport::TcpOptions{g.host, g.port, true};
      break;
    case GripperTransport::kUdp: {
      transport::UdpOptions u;
      u.host = g.host;
      u.port = g.port;
      u.local_port = g.local_port;
      c.transport = u;
      break;
    }
    case GripperTransport::kSerial: {
      transport::SerialOptions s;
      s.device = g.device;
      s.baud = g.baud;
      c.transport = s;
      break;
    }
    case GripperTransport::kCan: {
      transport::CanOptions can;
      can.interface = g.can.interface;
      can.ids.tx = g.can.tx_id;
      can.ids.rx = g.can.rx_id;
      c.transport = can;
      break;
    }
  }
  c.request_timeout = std::chrono::milliseconds(g.timeout_ms);
  // A contact approach closes slowly on purpose (explorer.approach_speed): a whole stroke at a
  // few mm/s takes longer than the session's default bound on one motion.
  c.motion_timeout = std::chrono::seconds(120);
  c.update_period_ms = static_cast<std::uint16_t>(g.auto_update_period_ms);
  // Set and read back on every connect; the ceiling of every grip force sent (wsg50/session.hpp).
  c.force_ceiling = g.force_limit;
  if (g.soft_limit_minus && g.soft_limit_plus) {
    c.soft_limits = std::pair{*g.soft_limit_minus, *g.soft_limit_plus};
  }
  // Fingers carried in the gripper's 0xB0 script response: polled from the FRI cycle (the cell's
  // CyclePacer), and by the gripper session on its own while no cycles come.
  for (std::size_t i = 0; i < config.fingers.size(); ++i) {
    if (config.fingers[i].transport == FingerTransport::kWsgScript) {
      c.script_poll_period_ms = 2;
      c.tactile_finger = config.fingers[i].script_finger;
    }
  }
  return c;
}

std::shared_ptr<const tactile::Calibration> load_finger_calibration(const FingerConfig& finger,
                                                                    std::size_t index) {
  const auto format = finger.calibration_model == CalibrationModel::kLinear
                          ? tactile::CalibrationFormat::kLinear
                          : tactile::CalibrationFormat::kNetwork;
  auto calibration = tactile::load_calibration(finger.calibration_file.string(), format);
  if (!calibration) {
    throw ConfigError("fingers[" + std::to_string(index) +
                      "].calibration.file: " + calibration.error().message);
  }
  return std::shared_ptr<const tactile::Calibration>(std::move(*calibration));
}

std::vector<capture::DeviceLink> capture_links(const Config& config) {
  std::vector<capture::DeviceLink> links;
  capture::DeviceLink fri_link;
  fri_link.device = capture::Device::kFri;
  fri_link.link = capture::Link::kUdp;
  fri_link.local = endpoint(config.fri.local_address, config.fri.port);
  // The controller sends from the client's own port number (protocols.md §3.1) unless configured.
  fri_link.remote =
      endpoint(config.fri.controller_address, config.fri.controller_port.value_or(config.fri.port));
  links.push_back(fri_link);
  if (config.gripper.transport == GripperTransport::kTcp ||
      config.gripper.transport == GripperTransport::kUdp) {
    capture::DeviceLink g;
    g.device = capture::Device::kWsg50;
    g.link = config.gripper.transport == GripperTransport::kTcp ? capture::Link::kTcp
                                                                : capture::Link::kUdp;
    g.local = endpoint("127.0.0.1", config.gripper.transport == GripperTransport::kUdp
                                        ? config.gripper.local_port
                                        : std::uint16_t{0});
    g.remote = endpoint(config.gripper.host, config.gripper.port);
    links.push_back(g);
  } else {
    // On RS-232 or CAN: the byte stream as palpa's serial records (docs/capture.md).
    capture::DeviceLink g;
    g.device = capture::Device::kWsg50;
    g.link = capture::Link::kSerial;
    links.push_back(g);
  }
  for (std::size_t i = 0; i < config.fingers.size(); ++i) {
    const FingerConfig& f = config.fingers[i];
    if (f.transport == FingerTransport::kTcp) {
      capture::DeviceLink l;
      l.device = i == 0 ? capture::Device::kFinger1 : capture::Device::kFinger2;
      l.link = capture::Link::kTcp;
      l.local = endpoint("127.0.0.1", 0);
      l.remote = endpoint(f.host, f.port);
      links.push_back(l);
    } else if (f.transport == FingerTransport::kSerial) {
      // On a tty: palpa's serial records (docs/capture.md), told apart by their device byte.
      capture::DeviceLink l;
      l.device = i == 0 ? capture::Device::kFinger1 : capture::Device::kFinger2;
      l.link = capture::Link::kSerial;
      links.push_back(l);
    }
  }
  return links;
}

}  // namespace palpa::daemon
