// Which rotate poses a trace holds (estimation/pose_set.hpp): the shared thesis-pose traces are
// the thesis's, every palpa-pose one is not, and the rule's edges on synthetic poses.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "estimation/pose_set.hpp"
#include "estimation/trace.hpp"

namespace palpa::estimation {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

// A trace with only rotate samples: two per pose, each pose the start turned about `axis`.
Trace poses(const std::vector<std::pair<Eigen::Vector3d, double>>& turns) {
  // The shared traces' start: grasp z horizontal, gravity along −y of the grasp frame.
  const Eigen::Matrix3d start =
      (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished().transpose();
  Trace t;
  double time = 0.0;
  int step = 0;
  for (const auto& [axis, angle] : turns) {
    for (int i = 0; i < 2; ++i) {
      Sample s;
      s.t = time += 0.01;
      s.phase = Phase::kRotate;
      s.step = step;
      s.rotation = start * Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
      t.samples.push_back(s);
    }
    ++step;
  }
  return t;
}

std::vector<std::pair<Eigen::Vector3d, double>> thesis_arc(const Eigen::Vector3d& axis) {
  std::vector<std::pair<Eigen::Vector3d, double>> out;
  for (const double deg : kThesisTiltsDeg) {
    out.emplace_back(axis, deg * kDeg);
  }
  return out;
}

TEST(PoseSet, TheThesisArcAboutAnyOneAxisIsTheThesis) {
  EXPECT_EQ(pose_set_of(poses(thesis_arc(Eigen::Vector3d::UnitX()))), PoseSet::kThesis);
  EXPECT_EQ(pose_set_of(poses(thesis_arc(Eigen::Vector3d::UnitZ()))), PoseSet::kThesis);
  EXPECT_EQ(pose_set_of(poses(thesis_arc(Eigen::Vector3d(1, 2, 0)))), PoseSet::kThesis);
  // A slight wobble of the measured axis is tolerated.
  EXPECT_EQ(pose_set_of(poses({{Eigen::Vector3d::UnitX(), 0.0},
                               {Eigen::Vector3d::UnitX(), 5 * kDeg},
                               {Eigen::Vector3d(1, 0.01, 0), 10 * kDeg}})),
            PoseSet::kThesis);
}

TEST(PoseSet, WiderTiltsTwoAxesOrOnePoseAreNot) {
  auto wide = thesis_arc(Eigen::Vector3d::UnitX());
  wide.back().second = 11 * kDeg;  // past 10° + 0.5°
  EXPECT_EQ(pose_set_of(poses(wide)), PoseSet::kPalpa);
  auto two_axes = thesis_arc(Eigen::Vector3d::UnitX());
  two_axes.emplace_back(Eigen::Vector3d::UnitZ(), 5 * kDeg);
  EXPECT_EQ(pose_set_of(poses(two_axes)), PoseSet::kPalpa);
  // An axis 2° off the first turn's: not one axis.
  EXPECT_EQ(pose_set_of(poses({{Eigen::Vector3d::UnitX(), 0.0},
                               {Eigen::Vector3d::UnitX(), 5 * kDeg},
                               {Eigen::Vector3d(1, std::tan(2 * kDeg), 0), 10 * kDeg}})),
            PoseSet::kPalpa);
  EXPECT_EQ(pose_set_of(poses({{Eigen::Vector3d::UnitX(), 0.0}})), PoseSet::kPalpa);
  // Both sides of one axis (palpa's planner with the other axis left out at its 10° minimum):
  // balanced, not the thesis's one-sided arc.
  EXPECT_EQ(pose_set_of(poses({{Eigen::Vector3d::UnitX(), 0.0},
                               {Eigen::Vector3d::UnitX(), 10 * kDeg},
                               {Eigen::Vector3d::UnitX(), -10 * kDeg}})),
            PoseSet::kPalpa);
  // No turn beyond the tolerance: one pose, not an arc.
  EXPECT_EQ(
      pose_set_of(poses({{Eigen::Vector3d::UnitX(), 0.0}, {Eigen::Vector3d::UnitX(), 0.2 * kDeg}})),
      PoseSet::kPalpa);
  EXPECT_EQ(pose_set_of(Trace{}), PoseSet::kPalpa);
}

// The shared traces: *.thesis.* hold the thesis's poses, *.palpa.* and recognition/ palpa's.
TEST(PoseSet, SharedTracesByTheirNames) {
  int thesis = 0, palpa = 0;
  for (const auto& entry :
       fs::recursive_directory_iterator(fs::path(PALPA_TEST_DATA_DIR) / "traces")) {
    const std::string name = entry.path().filename().string();
    if (!name.ends_with(".jsonl")) {
      continue;
    }
    std::ifstream in(entry.path());
    auto trace = read_trace(in);
    ASSERT_TRUE(trace) << name << ": " << trace.error().message;
    const bool named_thesis = name.find(".thesis.") != std::string::npos;
    EXPECT_EQ(pose_set_of(*trace), named_thesis ? PoseSet::kThesis : PoseSet::kPalpa) << name;
    ++(named_thesis ? thesis : palpa);
  }
  EXPECT_EQ(thesis, 3);
  EXPECT_GE(palpa, 17);
}

}  // namespace
}  // namespace palpa::estimation
