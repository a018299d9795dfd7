#include <algorithm>
#include <numbers>

#include "config/config.hpp"
#include "daemon/explorer/options.hpp"

namespace palpa::daemon::explorer {

ExplorerOptions options_from_config(const Config& config) {
  ExplorerOptions o;
  o.phases = config.explorer.phases;
  o.limits.max_grip_force = config.limits.max_grip_force;
  // The planner moves every joint at one speed: the slowest of the per-joint limits.
  o.limits.joint_speed_limit = *std::min_element(config.limits.joint_speed_limit.begin(),
                                                 config.limits.joint_speed_limit.end());
  o.limits.max_force = config.limits.max_force;
  o.limits.max_torque = config.limits.max_torque;
  for (Eigen::Index r = 0; r < 3; ++r) {
    for (Eigen::Index c = 0; c < 3; ++c) {
      o.rotation_flange_grasp(r, c) = config.tool.R_f_g[static_cast<std::size_t>(3 * r + c)];
    }
  }
  o.d_offset = config.tool.d_offset;
  o.contact_threshold = config.explorer.contact_threshold;
  o.rotate_grip_force = config.explorer.rotate_grip_force;
  o.slide_grip_force = config.explorer.slide_grip_force;
  o.squeeze_max_force = config.explorer.squeeze_max_force;
  o.on_abort = config.explorer.on_abort;
  o.open_width = config.explorer.open_width;
  const ExplorerConfig& x = config.explorer;
  o.approach_speed = x.approach_speed;
  o.pad_steps = x.pad_steps;
  o.pad_step = x.pad_step;
  o.squeeze_steps = x.squeeze_steps;
  o.squeeze_step = x.squeeze_step;
  o.step_hold = x.step_hold;
  o.lift_height = x.lift_height;
  o.poses.tilt = x.rotate_tilt_deg * std::numbers::pi / 180.0;
  o.poses.pose_set = x.rotate_poses == RotatePoses::kThesis ? estimation::PoseSet::kThesis
                                                            : estimation::PoseSet::kPalpa;
  o.pose_hold = x.pose_hold;
  o.poses.grasp_offset = Eigen::Vector3d(x.grasp_offset[0], x.grasp_offset[1], x.grasp_offset[2]);
  o.slide_speeds = x.slide_speeds;
  o.slide_time = x.slide_time;
  o.slide_hold = x.slide_hold;
  o.limits.max_finger_age = x.max_finger_age_ms * 1e-3;
  o.torsion_coefficient = x.torsion_coefficient;
  o.rotate_grip_max = x.rotate_grip_max.value_or(x.rotate_grip_force);
  o.torsion_margin = x.torsion_margin;
  o.com_hang_bound = x.com_hang_bound;
  if (x.pad_k) {
    estimation::PadEstimate pad;
    pad.model = x.pad_n == 2.0 ? "quadratic" : "power";
    pad.k = *x.pad_k;
    pad.n = x.pad_n;
    o.pad = pad;
  }
  // The pad calibration's rigidity check takes the pads' exponent as configured (pad_model.hpp).
  o.estimation.pad.series_exponent = x.pad_n;
  o.estimation.contact_threshold = o.contact_threshold;
  o.estimation.mass_com.com_std_bound = config.explorer.com_std_bound;
  return o;
}

}  // namespace palpa::daemon::explorer
