#include "daemon/config.hpp"
#include "daemon/explorer/options.hpp"

namespace palpa::daemon::explorer {
namespace {

estimation::Phase to_phase(daemon::Phase p) {
  switch (p) {
    case daemon::Phase::pad_calibration:
      return estimation::Phase::kPadCalibration;
    case daemon::Phase::contact:
      return estimation::Phase::kContact;
    case daemon::Phase::rotate:
      return estimation::Phase::kRotate;
    case daemon::Phase::squeeze:
      return estimation::Phase::kSqueeze;
    case daemon::Phase::slide:
      return estimation::Phase::kSlide;
  }
  return estimation::Phase::kContact;
}

}  // namespace

ExplorerOptions options_from_config(const Config& config) {
  ExplorerOptions o;
  o.phases.clear();
  for (const daemon::Phase p : config.explorer.phases) {
    o.phases.push_back(to_phase(p));
  }
  o.limits.max_grip_force = config.limits.max_grip_force;
  o.limits.joint_speed_limit = config.limits.joint_speed_limit;
  o.limits.max_force = config.limits.max_force;
  o.limits.max_torque = config.limits.max_torque;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      o.rotation_flange_grasp(r, c) = config.tool.R_f_g[static_cast<std::size_t>(3 * r + c)];
    }
  }
  o.d_offset = config.tool.d_offset;
  o.contact_threshold = config.explorer.contact_threshold;
  o.rotate_grip_force = config.explorer.rotate_grip_force;
  o.slide_grip_force = config.explorer.slide_grip_force;
  o.squeeze_max_force = config.explorer.squeeze_max_force;
  o.on_abort = config.explorer.on_abort == AbortAction::open ? AbortGripper::kOpen : AbortGripper::kHold;
  o.estimation.contact_threshold = o.contact_threshold;
  o.estimation.mass_com.com_std_bound = config.explorer.com_std_bound;
  return o;
}

}  // namespace palpa::daemon::explorer
