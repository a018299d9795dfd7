// A scripted exploration of the world, recorded as a palpa-trace (trace-v1.md) with the estimation
// library's types: the phases of physics.md §4 in the order of the shared test traces, samples at
// 100 Hz. It lets the simulator's output be compared with the shared traces and run through
// `palpactl estimate` without the daemon. The readings are the world's (every effect of physics.md
// §2 but the 12-bit quantisation, which the tactile emulator adds live and which is ~0.002 N;
// with the realistic world on, the recorder rounds them to its quanta, realism.hpp), the poses
// what the robot measures (World::measured_grasp_rotation).
#pragma once

#include <optional>

#include "estimation/pose_set.hpp"
#include "estimation/trace.hpp"
#include "palpa/result.hpp"
#include "tools/sim/world/world.hpp"

namespace palpa::sim {

struct RecordingPlan {
  // A pad_calibration phase on a rigid object instead of contact and squeeze; the trace then
  // carries no pad model in its header. Unset: the pads are calibrated on a rigid object. (The
  // shared traces calibrate only on resin_block; their rigid tomato soup can is squeezed with the
  // gripper's pad.)
  std::optional<bool> pad_calibration;
  double sample_rate = 100.0;       // Hz
  double approach_speed = 0.001;    // m/s, closing until contact
  double contact_threshold = 0.10;  // N, true grip force that ends the approach
  int pad_steps = 10;               // pad_calibration (rigid objects)
  double pad_step = 1.25e-4;        // m
  int squeeze_steps = 10;
  double squeeze_step = 3e-4;         // m (position steps, the object resting; pad_step if rigid)
  double squeeze_force_limit = 12.0;  // N, the step that would pass it is not made
  double step_hold = 0.6;             // s after each settled step
  double grip_force = 8.0;            // N, rotate (force control)
  double lift = 0.06;                 // m, above the support before rotating
  // Rotate poses: palpa's (start, +tilt about grasp x, ±tilt about z, +tilt/2 about x), or the
  // source thesis's 0, 2.5, 5, 7.5, 10° about sensor (= grasp) x (physics.md §3.1,
  // estimation/pose_set.hpp), where tilt_deg is not used.
  estimation::PoseSet poses = estimation::PoseSet::kPalpa;
  double tilt_deg = 40.0;
  double pose_move = 1.5;   // s per pose motion
  double pose_hold = 1.0;   // s
  double slide_grip = 4.0;  // N
  double slide_open_margin =
      0.002;  // m beyond the contact width: the fingers leave the object first
  double slide_speeds[2] = {0.0025, 0.014};  // m/s, the second in the opposite direction
  double slide_time = 2.0;                   // s of motion per speed
  double slide_hold = 2.0;                   // s after each stop
};

// Runs the plan on `world` (which must be fresh: object on its support, fingers open) and returns
// the trace; fails if a motion is out of the arm's reach or the object is lost.
Result<estimation::Trace> record_exploration(World& world, const RecordingPlan& plan = {});

}  // namespace palpa::sim
