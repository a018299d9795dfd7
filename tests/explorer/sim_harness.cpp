#include "sim_harness.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace palpa::daemon::explorer::test {

const sim::Catalog& catalog() {
  static const sim::Catalog c = [] {
    auto loaded = sim::load_catalog(std::string(PALPA_SOURCE_DIR) + "/config/catalog.yaml");
    if (!loaded) {
      throw std::runtime_error(loaded.error().message);
    }
    return *loaded;
  }();
  return c;
}

sim::WorldConfig world_config_for(const std::string& object, std::uint64_t seed) {
  auto c = sim::world_config(catalog(), object, seed);
  if (!c) {
    throw std::runtime_error(c.error().message);
  }
  return *c;
}

ExplorerOptions options_for(const sim::WorldConfig& world) {
  ExplorerOptions o;
  o.rotation_flange_grasp = world.rotation_flange_grasp;
  o.d_offset = world.d_offset;
  estimation::PadEstimate pad;
  pad.model = world.pad.n == 2.0 ? "quadratic" : "power";
  pad.k = world.pad.k;
  pad.n = world.pad.n;
  o.pad = pad;
  o.poses.grasp_offset = world.position_flange_grasp;
  return o;
}

void SimGripperPort::command(const GripperCommand& c) noexcept {
  ++count_;
  last_ = c;
  sim::Gripper& g = world_.gripper();
  switch (c.kind) {
    case GripperCommandKind::kMove:
      g.move(c.width, c.speed);
      break;
    case GripperCommandKind::kGrasp:
      g.set_force_limit(c.force);
      g.grasp(c.speed, std::max(0.0, c.width - 0.01));
      break;
    case GripperCommandKind::kRelease:
      g.release(c.width, c.speed);
      break;
    case GripperCommandKind::kStop:
      g.stop();
      break;
    case GripperCommandKind::kSetForceLimit:
      g.set_force_limit(c.force);
      break;
  }
  // A new motion supersedes the pending ones (as on the WSG 50, where they end E_CMD_ABORTED).
  const bool motion = c.kind != GripperCommandKind::kSetForceLimit;
  for (auto& p : pending_) {
    if (motion && p.active && p.kind != GripperCommandKind::kSetForceLimit) {
      p.active = false;
    }
  }
  for (auto& p : pending_) {
    if (!p.active) {
      p = Pending{c.id, c.kind, true};
      return;
    }
  }
}

void SimGripperPort::report(Explorer& explorer) {
  const sim::Gripper& g = world_.gripper();
  for (auto& p : pending_) {
    if (!p.active) {
      continue;
    }
    bool done = false;
    bool ok = true;
    switch (p.kind) {
      case GripperCommandKind::kMove:
      case GripperCommandKind::kRelease:
        done = !g.moving();
        break;
      case GripperCommandKind::kGrasp:
        done = g.mode() == sim::GripperMode::kHolding || g.mode() == sim::GripperMode::kNoPartFound;
        ok = g.mode() == sim::GripperMode::kHolding;
        break;
      case GripperCommandKind::kStop:
      case GripperCommandKind::kSetForceLimit:
        done = true;
        break;
    }
    if (done) {
      p.active = false;
      explorer.on_gripper_done(p.id, ok, ok ? "" : "no part found");
    }
  }
}

RecordingSink::RecordingSink() {
  event_kinds.reserve(4096);
  ended.reserve(8);
}

void RecordingSink::sample(const estimation::Sample&) noexcept {
  ++samples;
}
void RecordingSink::event(const estimation::Event& e) noexcept {
  if (event_kinds.size() < event_kinds.capacity()) {
    event_kinds.push_back(e.kind);
  }
}
void RecordingSink::progress(const Progress& p) noexcept {
  ++progress_calls;
  if (p.fraction + 1e-12 < last_fraction) {
    fraction_monotonic = false;
  }
  last_fraction = p.fraction;
  if (p.phase) {
    const auto i = static_cast<std::size_t>(*p.phase);
    max_steps[i] = std::max(max_steps[i], p.steps);
    max_hold[i] = std::max(max_hold[i], p.step + 1);
    if (p.steps > 0 && p.step + 1 > p.steps) {
      hold_within_steps = false;
    }
  }
}
void RecordingSink::phase_ended(Phase phase) noexcept {
  if (ended.size() < ended.capacity()) {
    ended.push_back(phase);
  }
}
void RecordingSink::finished(const RunOutcome& outcome) noexcept {
  status = outcome.status;
  ++finished_calls;
}

Harness::Harness(const sim::WorldConfig& world_config, const ExplorerOptions& options)
    : world(world_config), port(world), explorer(options, port, sink) {
  last_input = input();
}

CycleInput Harness::input() const {
  CycleInput in;
  in.t = static_cast<double>(cycles) * period;
  in.dt = period;
  in.q = world.arm().position();
  in.rotation_base_grasp = world.grasp_rotation();
  in.commanding = true;
  for (int i = 0; i < 2; ++i) {
    FingerInput& f = in.fingers[static_cast<std::size_t>(i)];
    f.wrench = world.reading(i + 1);
    f.age = world.time() - world.reading_time(i + 1);
    f.ok = true;
  }
  in.gripper.width = world.width_reading();
  in.gripper.force = world.grip_reading();
  in.gripper.speed = world.gripper().speed();
  in.gripper.connected = true;
  in.gripper.fault = false;
  in.gripper.busy = world.gripper().moving();
  return in;
}

CycleOutput Harness::cycle() {
  ++cycles;
  world.advance_to(static_cast<double>(cycles) * period);
  port.report(explorer);
  max_grip = std::max(max_grip, world.gripper().force());
  CycleInput in = input();
  if (tamper) {
    tamper(in);
  }
  last_input = in;
  last_output = explorer.cycle(in);
  if (last_output.joint_target) {
    if (previous_target) {
      max_target_step = std::max(
          max_target_step, (*last_output.joint_target - *previous_target).cwiseAbs().maxCoeff());
    }
    previous_target = last_output.joint_target;
    world.arm().command(*last_output.joint_target);
  }
  return last_output;
}

bool Harness::run_until_done(double seconds) {
  const std::uint64_t end = cycles + static_cast<std::uint64_t>(std::llround(seconds / period));
  while (explorer.running() && cycles < end) {
    cycle();
  }
  return !explorer.running();
}

bool Harness::run_until(const std::function<bool()>& until, double seconds) {
  const std::uint64_t end = cycles + static_cast<std::uint64_t>(std::llround(seconds / period));
  while (explorer.running() && cycles < end) {
    cycle();
    if (until()) {
      return true;
    }
  }
  return false;
}

}  // namespace palpa::daemon::explorer::test
