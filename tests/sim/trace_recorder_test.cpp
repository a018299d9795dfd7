// A scripted exploration of the world as a palpa-trace: valid for the strict reader, with the
// phases of the shared traces, and carrying the world's physics.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <sstream>

#include "estimation/pose_set.hpp"
#include "tests/sim/world_helpers.hpp"
#include "tools/sim/world/trace_recorder.hpp"

namespace palpa::sim {
namespace {

using namespace palpa::sim::testing;
using estimation::EventKind;
using estimation::Phase;

estimation::Trace recorded(const std::string& object, std::uint64_t seed,
                           const RecordingPlan& plan = {}) {
  World w(config_for(object, seed));
  auto trace = record_exploration(w, plan);
  EXPECT_TRUE(trace.ok()) << (trace.ok() ? "" : trace.error().message);
  // Through the writer and the strict reader.
  std::stringstream text;
  EXPECT_TRUE(estimation::write_trace(text, *trace).ok());
  auto back = estimation::read_trace(text);
  EXPECT_TRUE(back.ok()) << (back.ok() ? "" : back.error().message);
  return back.ok() ? *back : estimation::Trace{};
}

TEST(SimTraceRecorder, LinearObjectTraceHasThePhasesAndThePhysics) {
  const estimation::Trace t = recorded("denkmit_m", 102);
  ASSERT_FALSE(t.samples.empty());
  EXPECT_EQ(t.header.label, "denkmit_m");
  EXPECT_DOUBLE_EQ(t.header.d_offset, -0.008);
  ASSERT_TRUE(t.header.pad.has_value());
  int starts[5] = {0, 0, 0, 0, 0};
  int contact_events = 0;
  int stops = 0;
  for (const auto& e : t.events) {
    if (e.kind == EventKind::kPhaseStart) {
      ++starts[static_cast<int>(*e.phase)];
    }
    if (e.kind == EventKind::kContact) {
      ++contact_events;
      EXPECT_NEAR(*e.width, 0.070, 2e-4);  // object width − d_offset
    }
    if (e.kind == EventKind::kStop) {
      ++stops;
    }
  }
  EXPECT_EQ(starts[static_cast<int>(Phase::kContact)], 1);
  EXPECT_EQ(starts[static_cast<int>(Phase::kSqueeze)], 1);
  EXPECT_EQ(starts[static_cast<int>(Phase::kRotate)], 1);
  EXPECT_EQ(starts[static_cast<int>(Phase::kSlide)], 1);
  EXPECT_EQ(starts[static_cast<int>(Phase::kPadCalibration)], 0);
  EXPECT_EQ(contact_events, 1);
  EXPECT_EQ(stops, 2);
  // Samples at 100 Hz; rotate samples carry R, slide samples v.
  EXPECT_NEAR(t.samples[1].t - t.samples[0].t, 0.01, 1e-9);
  double max_tilt = 0.0;
  double max_speed = 0.0;
  for (const auto& s : t.samples) {
    if (s.phase == Phase::kRotate) {
      ASSERT_TRUE(s.rotation.has_value());
      const Eigen::Vector3d g = s.rotation->transpose() * Eigen::Vector3d(0, 0, -9.81);
      max_tilt = std::max(max_tilt, std::acos(std::clamp(-g.y() / 9.81, -1.0, 1.0)));
      // Force control: the grip holds at 8 N (the gripper's reading, σ 0.05 N); both sensors see it
      // as Fz < 0, each with its share of the weight along the grasp line (up to 1.8 N at 40°).
      ASSERT_TRUE(s.grip.has_value());
      EXPECT_NEAR(*s.grip, 8.0, 0.3);
      EXPECT_LT(s.f1(2), -5.0);
      EXPECT_LT(s.f2(2), -5.0);
    }
    if (s.phase == Phase::kSlide) {
      ASSERT_TRUE(s.v.has_value());
      max_speed = std::max(max_speed, s.v->head<2>().norm());
    }
  }
  EXPECT_NEAR(max_tilt * 180.0 / 3.141592653589793, 40.0, 0.5);
  EXPECT_NEAR(max_speed, 0.014, 0.002);
}

TEST(SimTraceRecorder, RigidObjectCalibratesThePads) {
  const estimation::Trace t = recorded("resin_block", 101);
  EXPECT_FALSE(t.header.pad.has_value());  // the trace carries its own pad_calibration
  int settled = 0;
  for (const auto& e : t.events) {
    if (e.kind == EventKind::kSettled && e.phase == Phase::kPadCalibration) {
      ++settled;
    }
  }
  EXPECT_EQ(settled, 10);
}

// The thesis's poses (physics.md §3.1): 0, 2.5, 5, 7.5, 10° about grasp x, told apart from palpa's
// by the poses alone (estimation/pose_set.hpp), on the realistic world's measured poses.
TEST(SimTraceRecorder, ThesisPosesAreTheThesisArcAboutGraspX) {
  RecordingPlan plan;
  plan.poses = estimation::PoseSet::kThesis;
  const estimation::Trace t = recorded("denkmit_m", 202, plan);
  std::map<int, Eigen::Matrix3d> last;
  for (const auto& s : t.samples) {
    if (s.phase == Phase::kRotate) {
      ASSERT_TRUE(s.rotation.has_value());
      last[s.step] = *s.rotation;
    }
  }
  ASSERT_EQ(last.size(), estimation::kThesisTiltsDeg.size());
  const Eigen::Matrix3d start = last.begin()->second;
  for (const auto& [step, rotation] : last) {
    // Each pose is the start pose turned about its own x axis (what the robot measures: the
    // recorder commands the measured pose).
    const Eigen::AngleAxisd turn(start.transpose() * rotation);
    EXPECT_NEAR(turn.angle() * 180.0 / 3.141592653589793,
                estimation::kThesisTiltsDeg[static_cast<std::size_t>(step)], 0.05)
        << step;
    if (step > 0) {
      EXPECT_GT(std::abs(turn.axis().x()), std::cos(0.5 * 3.141592653589793 / 180.0)) << step;
    }
  }
  EXPECT_EQ(estimation::pose_set_of(t), estimation::PoseSet::kThesis);
  EXPECT_EQ(estimation::pose_set_of(recorded("denkmit_m", 202)), estimation::PoseSet::kPalpa);
}

}  // namespace
}  // namespace palpa::sim
