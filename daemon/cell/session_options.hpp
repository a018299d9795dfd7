// The device sessions' options from palpad's configuration: pure conversions, tested without
// sockets (tests/daemon), used by the cell to build its sessions and by palpad --replay and the
// capture rotation for the capture's links.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "capture/format.hpp"
#include "config/config.hpp"
#include "drivers/fri/client_session.hpp"
#include "drivers/tactile/calibration.hpp"
#include "drivers/wsg50/session.hpp"

namespace palpa::daemon {

// The pieces of the configuration the device sessions are made from (pure, tested without sockets).
// Each throws ConfigError naming the key when the configuration cannot be turned into a session
// (e.g. a host name where an address is needed, a calibration file that does not load).
fri::ClientConfig fri_client_config(const Config& config);
wsg50::SessionConfig gripper_session_config(const Config& config);
std::shared_ptr<const tactile::Calibration> load_finger_calibration(const FingerConfig& finger,
                                                                    std::size_t index);
// Where each device's bytes go in a capture (docs/capture.md).
std::vector<capture::DeviceLink> capture_links(const Config& config);

}  // namespace palpa::daemon
