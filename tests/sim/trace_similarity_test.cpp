// A trace recorded from palpa-sim's world (record_exploration) is statistically like the shared
// trace of the same catalog object (tests/data/traces, the project's copy of ../shared/data/traces,
// written by an independent simulator), and the estimator gets the same accuracy on both (issue 7).
//
// Compared, each trace on its own where a bound is physics.md's, sim against shared where it is a
// ratio: the header (label, d_offset, tool, pad model), the phases and their order, the sample
// rate; the fingertip noise per finger and axis in free air and in the still holds (line-detrended,
// sim / shared within 0.5–2×); the offsets in free air (physics.md §2: ±0.5 N, ±5 mN·m); the
// Fz→Fx/Fy crosstalk over the closing holds (1–5 %); the width and grip readings' noise; the grip
// force levels of squeeze, rotate and slide (within 0.5–2×); the weight in the grasp frame at every
// rotate pose; the slide plateau's sign and size. The drift (≈ 0.01 N/√min, a few mN over a 40 s
// trace against 0.03 N of noise per sample) is not observable in one trace and is not compared.
//
// The estimates of both traces are held to the bounds the shared traces meet with the estimator
// (tests/estimation/traces_test.cpp): mass 1 %, COM 2 mm per axis, stiffness 3 % (secant at 5 N for
// a power law), μ_s and μ_k 0.03, the pad of a pad_calibration 3 %. The test prints the table of
// docs/sim.md ("Recorded traces against the shared ones").
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "estimation/estimate_trace.hpp"
#include "estimation/stiffness.hpp"
#include "estimation/trace.hpp"
#include "tests/sim/world_helpers.hpp"
#include "tools/sim/world/trace_recorder.hpp"

namespace palpa::sim {
namespace {

namespace fs = std::filesystem;
using namespace palpa::sim::testing;
using estimation::EventKind;
using estimation::Phase;
using estimation::Sample;
using estimation::Trace;

constexpr double kGravity = 9.81;
constexpr double kLowRatio = 0.5;  // sim / shared for noise and force levels
constexpr double kHighRatio = 2.0;

// ---- the two traces
// ------------------------------------------------------------------------------

struct Truth {
  double mass = 0.0;
  std::array<double, 3> com{};
  std::string stiffness_model;  // rigid | linear | power
  double k = 0.0;
  double n = 1.0;
  double mu_s = 0.0;
  double mu_k = 0.0;
  double pad_k = 0.0;
};

struct Case {
  std::string object;
  std::string shared_file;  // under tests/data/traces
  std::uint64_t seed;       // the shared trace's seed, reused for the world
  bool pad_calibration;     // as the shared trace: only resin_block calibrates the pads
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.object << " against " << c.shared_file;
}

Trace read_file(const fs::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path << ": cannot open";
  auto t = estimation::read_trace(in);
  EXPECT_TRUE(t.ok()) << path << ": " << (t.ok() ? "" : t.error().message);
  return t.ok() ? *t : Trace{};
}

Truth truth_file(const fs::path& trace) {
  fs::path p = trace;
  p.replace_extension(".truth.json");
  std::ifstream in(p);
  const auto j = nlohmann::json::parse(in);
  Truth t;
  t.mass = j["mass"].get<double>();
  for (std::size_t i = 0; i < 3; ++i) {
    t.com[i] = j["com"][i].get<double>();
  }
  t.stiffness_model = j["stiffness"]["model"].get<std::string>();
  if (t.stiffness_model != "rigid") {
    t.k = j["stiffness"]["k"].get<double>();
    t.n = j["stiffness"]["n"].get<double>();
  }
  t.mu_s = j["mu_s"].get<double>();
  t.mu_k = j["mu_k"].get<double>();
  t.pad_k = j["pad"]["k"].get<double>();
  return t;
}

Truth truth_of(const WorldConfig& c) {
  Truth t;
  t.mass = c.object.mass;
  t.com = c.object.com;
  switch (c.object.stiffness.kind) {
    case StiffnessKind::kRigid:
      t.stiffness_model = "rigid";
      break;
    case StiffnessKind::kLinear:
      t.stiffness_model = "linear";
      break;
    case StiffnessKind::kPower:
      t.stiffness_model = "power";
      break;
  }
  t.k = c.object.stiffness.k;
  t.n = c.object.stiffness.n;
  t.mu_s = c.object.friction.mu_s;
  t.mu_k = c.object.friction.mu_k;
  t.pad_k = c.pad.k;
  return t;
}

// The world's exploration, through the writer and the strict reader as `palpactl estimate` reads
// it.
Trace record(const Case& c, double* pivot_angle) {
  World w(config_for(c.object, c.seed));
  RecordingPlan plan;
  plan.pad_calibration = c.pad_calibration;
  auto trace = record_exploration(w, plan);
  EXPECT_TRUE(trace.ok()) << (trace.ok() ? "" : trace.error().message);
  if (!trace.ok()) {
    return {};
  }
  *pivot_angle = w.pivot_angle();
  std::stringstream text;
  EXPECT_TRUE(estimation::write_trace(text, *trace).ok());
  auto back = estimation::read_trace(text);
  EXPECT_TRUE(back.ok()) << (back.ok() ? "" : back.error().message);
  return back.ok() ? *back : Trace{};
}

// ---- statistics of one trace
// ---------------------------------------------------------------------

struct Segment {
  Phase phase = Phase::kContact;
  int step = 0;
  std::size_t begin = 0;  // sample indices [begin, end)
  std::size_t end = 0;
};

// The samples after an event (settled, stop) up to the next step or the end of the phase, without
// the first `skip`.
Segment after(const Trace& t, const estimation::Event& e, std::size_t skip) {
  Segment s{*e.phase, e.step.value_or(0), e.sample_index, e.sample_index};
  while (s.end < t.samples.size() && t.samples[s.end].phase == s.phase &&
         t.samples[s.end].step == s.step) {
    ++s.end;
  }
  s.begin = std::min(s.end, s.begin + skip);
  return s;
}

// Free air: the contact (or pad_calibration) phase before the contact event, less its last 0.3 s.
Segment free_air(const Trace& t) {
  Segment s;
  for (const auto& e : t.events) {
    if (e.kind == EventKind::kPhaseStart && s.end == 0) {
      s.phase = *e.phase;
      s.begin = e.sample_index;
    }
    if (e.kind == EventKind::kContact) {
      s.end = e.sample_index > 30 ? e.sample_index - 30 : 0;
      break;
    }
  }
  return s;
}

std::vector<Segment> holds(const Trace& t, std::initializer_list<Phase> phases, EventKind kind,
                           std::size_t skip) {
  std::vector<Segment> out;
  for (const auto& e : t.events) {
    if (e.kind != kind || !e.phase) {
      continue;
    }
    if (std::find(phases.begin(), phases.end(), *e.phase) == phases.end()) {
      continue;
    }
    const Segment s = after(t, e, skip);
    if (s.end > s.begin + 10) {
      out.push_back(s);
    }
  }
  return out;
}

// Pooled standard deviation about a straight line per segment (slow drift and settling removed).
double pooled_std(const Trace& t, const std::vector<Segment>& segments, const auto& value) {
  double rss = 0.0;
  double dof = 0.0;
  for (const auto& s : segments) {
    const double n = static_cast<double>(s.end - s.begin);
    if (n < 5) {
      continue;
    }
    double st = 0, sy = 0, stt = 0, sty = 0;
    for (std::size_t i = s.begin; i < s.end; ++i) {
      const double x = t.samples[i].t - t.samples[s.begin].t;
      const double y = value(t.samples[i]);
      st += x;
      sy += y;
      stt += x * x;
      sty += x * y;
    }
    const double slope = (n * sty - st * sy) / (n * stt - st * st);
    const double intercept = (sy - slope * st) / n;
    for (std::size_t i = s.begin; i < s.end; ++i) {
      const double x = t.samples[i].t - t.samples[s.begin].t;
      const double r = value(t.samples[i]) - intercept - slope * x;
      rss += r * r;
    }
    dof += n - 2.0;
  }
  return dof > 0 ? std::sqrt(rss / dof) : std::nan("");
}

// Finger f = 0 (finger 1) or 1 (finger 2).
const estimation::Wrench& finger(const Sample& s, std::size_t f) {
  return f == 0 ? s.f1 : s.f2;
}

estimation::Wrench mean_wrench(const Trace& t, const Segment& s, std::size_t f) {
  estimation::Wrench m = estimation::Wrench::Zero();
  for (std::size_t i = s.begin; i < s.end; ++i) {
    m += finger(t.samples[i], f);
  }
  return m / static_cast<double>(std::max<std::size_t>(1, s.end - s.begin));
}

// What the comparison needs of one trace.
struct Stats {
  std::vector<std::string> phases;  // in order of their phase_start
  int contact_events = 0;
  int closing_holds = 0;  // settled steps of pad_calibration and squeeze
  int rotate_poses = 0;
  int slide_stops = 0;
  double sample_period = 0.0;                         // median
  std::array<std::array<double, 6>, 2> noise_free{};  // [finger][axis]
  std::array<std::array<double, 6>, 2> noise_hold{};
  std::array<estimation::Wrench, 2> offset{};  // free-air mean
  std::array<Eigen::Vector2d, 2> crosstalk{};  // Fx, Fy per Fz over the closing holds (tared)
  double width_noise = 0.0;
  std::optional<double> grip_noise;
  double squeeze_force = 0.0;         // largest closing hold, tared −Fz of both fingers averaged
  double rotate_force = 0.0;          // mean over the rotate holds
  double slide_force = 0.0;           // mean over the holds after the slide stops
  double worst_weight_error = 0.0;    // largest |Σ F_g − m g_g| over the rotate holds, N
  std::vector<double> plateau_ratio;  // per stop and finger: |F_t| / F_n
  std::vector<double>
      plateau_along;  // per stop and finger: F_t · v̂ / |F_t| (−1: opposes the motion)
};

Stats stats_of(const Trace& t, double mass) {
  Stats st;
  for (const auto& e : t.events) {
    if (e.kind == EventKind::kPhaseStart) {
      st.phases.push_back(estimation::to_string(*e.phase));
    }
    if (e.kind == EventKind::kContact) {
      ++st.contact_events;
    }
    if (e.kind == EventKind::kStop) {
      ++st.slide_stops;
    }
    if (e.kind == EventKind::kSettled && e.phase == Phase::kRotate) {
      ++st.rotate_poses;
    }
    if (e.kind == EventKind::kSettled &&
        (e.phase == Phase::kSqueeze || e.phase == Phase::kPadCalibration)) {
      ++st.closing_holds;
    }
  }
  std::vector<double> dts;
  for (std::size_t i = 1; i < t.samples.size(); ++i) {
    if (t.samples[i].phase == t.samples[i - 1].phase) {
      dts.push_back(t.samples[i].t - t.samples[i - 1].t);
    }
  }
  std::nth_element(dts.begin(), dts.begin() + static_cast<long>(dts.size() / 2), dts.end());
  st.sample_period = dts.empty() ? 0.0 : dts[dts.size() / 2];

  const Segment air = free_air(t);
  const auto closing = holds(t, {Phase::kPadCalibration, Phase::kSqueeze}, EventKind::kSettled, 5);
  const auto rotate = holds(t, {Phase::kRotate}, EventKind::kSettled, 5);
  const auto stops = holds(t, {Phase::kSlide}, EventKind::kStop, 20);
  std::vector<Segment> still = closing;
  still.insert(still.end(), rotate.begin(), rotate.end());
  for (std::size_t f = 0; f < 2; ++f) {
    for (std::size_t a = 0; a < 6; ++a) {
      auto v = [f, a](const Sample& s) { return finger(s, f)(static_cast<Eigen::Index>(a)); };
      st.noise_free[f][a] = pooled_std(t, {air}, v);
      st.noise_hold[f][a] = pooled_std(t, still, v);
    }
    st.offset[f] = mean_wrench(t, air, f);
  }
  st.width_noise = pooled_std(t, closing, [](const Sample& s) { return s.width; });
  if (t.samples.front().grip) {
    st.grip_noise = pooled_std(t, closing, [](const Sample& s) { return s.grip.value_or(0.0); });
  }

  // Tared means; crosstalk through the origin of the tared (Fz, Fx|Fy) of the closing holds.
  auto tared = [&](const Segment& s, std::size_t f) -> estimation::Wrench {
    return mean_wrench(t, s, f) - st.offset[f];
  };
  for (std::size_t f = 0; f < 2; ++f) {
    double zz = 0, xz = 0, yz = 0;
    for (const auto& s : closing) {
      const auto m = tared(s, f);
      zz += m(2) * m(2);
      xz += m(0) * m(2);
      yz += m(1) * m(2);
    }
    st.crosstalk[f] = zz > 0 ? Eigen::Vector2d(xz / zz, yz / zz) : Eigen::Vector2d::Zero();
  }
  // A finger's force in the grasp frame, tared and with its crosstalk taken out (physics.md §1:
  // R_s1→g = I, R_s2→g = diag(−1, 1, −1)).
  auto grasp_force = [&](const Segment& s, std::size_t f) -> Eigen::Vector3d {
    const estimation::Wrench m = tared(s, f);
    Eigen::Vector3d force = m.head<3>();
    force.head<2>() -= st.crosstalk[f] * m(2);
    if (f == 1) {
      force = Eigen::Vector3d(-force.x(), force.y(), -force.z());
    }
    return force;
  };
  auto normal = [&](const Segment& s) { return -0.5 * (tared(s, 0)(2) + tared(s, 1)(2)); };
  for (const auto& s : closing) {
    st.squeeze_force = std::max(st.squeeze_force, normal(s));
  }
  for (const auto& s : rotate) {
    st.rotate_force += normal(s) / static_cast<double>(rotate.size());
    const Eigen::Matrix3d r = *t.samples[s.begin].rotation;
    const Eigen::Vector3d weight = mass * (r.transpose() * Eigen::Vector3d(0, 0, -kGravity));
    const Eigen::Vector3d sum = grasp_force(s, 0) + grasp_force(s, 1);
    st.worst_weight_error = std::max(st.worst_weight_error, (sum - weight).cwiseAbs().maxCoeff());
  }
  for (const auto& s : stops) {
    st.slide_force += normal(s) / static_cast<double>(stops.size());
    // The direction of the motion that stopped: the mean v of this step's moving samples.
    Eigen::Vector2d v = Eigen::Vector2d::Zero();
    for (const auto& sample : t.samples) {
      if (sample.phase == Phase::kSlide && sample.step == s.step && sample.v) {
        v += sample.v->head<2>();
      }
    }
    for (std::size_t f = 0; f < 2; ++f) {
      const Eigen::Vector2d ft = grasp_force(s, f).head<2>();
      const double fn = -tared(s, f)(2);
      st.plateau_ratio.push_back(ft.norm() / fn);
      st.plateau_along.push_back(ft.dot(v.normalized()) / ft.norm());
    }
  }
  return st;
}

// ---- the estimates
// -------------------------------------------------------------------------------

struct Row {
  std::string quantity;
  double truth = 0.0;
  std::optional<double> shared;
  std::optional<double> sim;
  double scale = 1.0;  // printed as value·scale
};

std::string cell(std::optional<double> v, double scale) {
  if (!v) {
    return "-";
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", *v * scale);
  return buf;
}

// Checks one estimate against its truth with the bounds of the shared traces; appends the
// quantities to `rows` (column `sim` or `shared`).
void check_estimate(const estimation::Estimate& e, const Truth& truth, bool sim,
                    std::vector<Row>& rows) {
  SCOPED_TRACE(sim ? "palpa-sim trace" : "shared trace");
  auto put = [&](const std::string& quantity, double t, std::optional<double> v, double scale) {
    auto it = std::find_if(rows.begin(), rows.end(),
                           [&](const Row& r) { return r.quantity == quantity; });
    if (it == rows.end()) {
      it = rows.insert(rows.end(), Row{quantity, t, {}, {}, scale});
    }
    (sim ? it->sim : it->shared) = v;
  };
  ASSERT_TRUE(e.mass);
  put("mass [kg]", truth.mass, e.mass->value, 1.0);
  EXPECT_NEAR(e.mass->value, truth.mass, 0.01 * truth.mass);
  ASSERT_TRUE(e.com);
  for (std::size_t i = 0; i < 3; ++i) {
    put(std::string("com ") + "xyz"[i] + " [mm]", truth.com[i], e.com->value[i], 1e3);
    ASSERT_TRUE(e.com->value[i]) << "COM component " << i << " not observable";
    EXPECT_NEAR(*e.com->value[i], truth.com[i], 0.002) << "COM component " << i;
  }
  ASSERT_TRUE(e.stiffness);
  EXPECT_STREQ(estimation::to_string(e.stiffness->model), truth.stiffness_model.c_str());
  if (truth.stiffness_model == "linear" && e.stiffness->k) {
    put("k [N/m]", truth.k, e.stiffness->k, 1.0);
    EXPECT_NEAR(*e.stiffness->k, truth.k, 0.03 * truth.k);
  } else if (truth.stiffness_model == "power") {
    const double expected = 5.0 / std::pow(5.0 / truth.k, 1.0 / truth.n);
    const auto secant = secant_stiffness(*e.stiffness, 5.0);
    put("k secant 5 N [N/m]", expected, secant, 1.0);
    put("n", truth.n, e.stiffness->n, 1.0);
    ASSERT_TRUE(secant);
    EXPECT_NEAR(*secant, expected, 0.03 * expected);
  }
  ASSERT_TRUE(e.friction && e.friction->mu_s && e.friction->mu_k);
  put("mu_s", truth.mu_s, e.friction->mu_s, 1.0);
  put("mu_k", truth.mu_k, e.friction->mu_k, 1.0);
  EXPECT_NEAR(*e.friction->mu_s, truth.mu_s, 0.03);
  EXPECT_NEAR(*e.friction->mu_k, truth.mu_k, 0.03);
  if (e.pad && e.pad->std) {  // calibrated from the trace's own pad_calibration phase
    put("pad k [N/m^2]", truth.pad_k, e.pad->k, 1.0);
    EXPECT_NEAR(e.pad->k, truth.pad_k, 0.03 * truth.pad_k);
  }
}

void print_table(const std::string& object, const std::vector<Row>& rows) {
  std::printf("%-24s %-20s %12s %12s %12s\n", "object", "quantity", "truth", "shared", "palpa-sim");
  for (const auto& r : rows) {
    std::printf("%-24s %-20s %12s %12s %12s\n", object.c_str(), r.quantity.c_str(),
                cell(r.truth, r.scale).c_str(), cell(r.shared, r.scale).c_str(),
                cell(r.sim, r.scale).c_str());
  }
  std::fflush(stdout);
}

// The statistics side by side (the first table of docs/sim.md's comparison).
void print_stats(const std::string& object, const Stats& sim, const Stats& shared) {
  struct Summary {
    double force_noise = 0, moment_noise = 0, hold_excess = 0, offset_f = 0, offset_m = 0;
    double crosstalk_min = 1, crosstalk_max = 0, plateau = 0;
  };
  auto summary = [](const Stats& s) {
    Summary out;
    for (std::size_t f = 0; f < 2; ++f) {
      for (std::size_t i = 0; i < 6; ++i) {
        (i < 3 ? out.force_noise : out.moment_noise) += s.noise_free[f][i] / 6.0;
        out.hold_excess = std::max(out.hold_excess, s.noise_hold[f][i] / s.noise_free[f][i]);
        double& o = i < 3 ? out.offset_f : out.offset_m;
        o = std::max(o, std::abs(s.offset[f](static_cast<Eigen::Index>(i))));
      }
      out.crosstalk_min = std::min(out.crosstalk_min, s.crosstalk[f].cwiseAbs().minCoeff());
      out.crosstalk_max = std::max(out.crosstalk_max, s.crosstalk[f].cwiseAbs().maxCoeff());
    }
    for (double r : s.plateau_ratio) {
      out.plateau += r / static_cast<double>(s.plateau_ratio.size());
    }
    return out;
  };
  const Summary a = summary(sim);
  const Summary b = summary(shared);
  auto row = [&](const char* what, double x, double y, int decimals) {
    char xs[32], ys[32];
    std::snprintf(xs, sizeof xs, "%.*f", decimals, x);
    std::snprintf(ys, sizeof ys, "%.*f", decimals, y);
    std::printf("%-24s %-34s %12s %12s\n", object.c_str(), what, ys, xs);
  };
  std::printf("%-24s %-34s %12s %12s\n", "object", "statistic", "shared", "palpa-sim");
  row("force noise, free air [N]", a.force_noise, b.force_noise, 4);
  row("moment noise, free air [mN m]", 1e3 * a.moment_noise, 1e3 * b.moment_noise, 3);
  row("noise holds / free air, max", a.hold_excess, b.hold_excess, 2);
  row("largest offset [N]", a.offset_f, b.offset_f, 3);
  row("largest offset [mN m]", 1e3 * a.offset_m, 1e3 * b.offset_m, 2);
  row("crosstalk |c| min", a.crosstalk_min, b.crosstalk_min, 3);
  row("crosstalk |c| max", a.crosstalk_max, b.crosstalk_max, 3);
  row("width noise [um]", 1e6 * sim.width_noise, 1e6 * shared.width_noise, 2);
  row("grip reading noise [N]", sim.grip_noise.value_or(0.0), shared.grip_noise.value_or(0.0), 3);
  row("largest closing force [N]", sim.squeeze_force, shared.squeeze_force, 2);
  row("rotate grip [N]", sim.rotate_force, shared.rotate_force, 2);
  row("slide normal force [N]", sim.slide_force, shared.slide_force, 2);
  row("weight error, worst pose [N]", sim.worst_weight_error, shared.worst_weight_error, 3);
  row("plateau |F_t|/F_n, mean", a.plateau, b.plateau, 3);
  row("rotate poses", sim.rotate_poses, shared.rotate_poses, 0);
  row("closing steps (settled)", sim.closing_holds, shared.closing_holds, 0);
  std::fflush(stdout);
}

// ---- the test
// ------------------------------------------------------------------------------------

std::string case_name(const ::testing::TestParamInfo<Case>& param) {
  return param.param.object;
}

class SimTraceSimilarity : public ::testing::TestWithParam<Case> {};

void expect_ratio(double sim, double shared, const std::string& what) {
  EXPECT_GE(sim / shared, kLowRatio) << what << ": sim " << sim << ", shared " << shared;
  EXPECT_LE(sim / shared, kHighRatio) << what << ": sim " << sim << ", shared " << shared;
}

TEST_P(SimTraceSimilarity, LikeTheSharedTraceAndEstimatedAsWell) {
  const Case& c = GetParam();
  const fs::path shared_path = fs::path(PALPA_TEST_DATA_DIR) / "traces" / c.shared_file;
  ASSERT_TRUE(fs::exists(shared_path))
      << shared_path << " missing (the project's copy of ../shared/data/traces)";
  const Trace shared = read_file(shared_path);
  const Truth shared_truth = truth_file(shared_path);
  double pivot = 0.0;
  const Trace sim = record(c, &pivot);
  ASSERT_FALSE(shared.samples.empty());
  ASSERT_FALSE(sim.samples.empty());
  const Truth sim_truth = truth_of(config_for(c.object, c.seed));
  // The object did not pivot in the grasp, so the catalog COM is the truth of the whole rotate
  // phase.
  EXPECT_NEAR(pivot, 0.0, 1e-9);

  // Header: the same object, tool and pad model (name; k within the 3 % of a calibration).
  EXPECT_EQ(sim.header.label, shared.header.label);
  EXPECT_DOUBLE_EQ(sim.header.d_offset, shared.header.d_offset);
  ASSERT_TRUE(sim.header.rotation_flange_grasp && shared.header.rotation_flange_grasp);
  EXPECT_TRUE(sim.header.rotation_flange_grasp->isApprox(*shared.header.rotation_flange_grasp));
  ASSERT_EQ(sim.header.pad.has_value(), shared.header.pad.has_value());
  if (sim.header.pad) {
    EXPECT_EQ(sim.header.pad->model, shared.header.pad->model);
    EXPECT_DOUBLE_EQ(sim.header.pad->n, shared.header.pad->n);
    EXPECT_NEAR(sim.header.pad->k, shared.header.pad->k, 0.03 * shared.header.pad->k);
  }

  const Stats a = stats_of(sim, sim_truth.mass);
  const Stats b = stats_of(shared, shared_truth.mass);
  print_stats(c.object, a, b);
  // Phases: the same ones in the same order, one contact event, enough closing steps and poses,
  // two slide stops; samples at the same rate.
  EXPECT_EQ(a.phases, b.phases);
  EXPECT_EQ(a.contact_events, 1);
  EXPECT_EQ(b.contact_events, 1);
  EXPECT_GE(a.closing_holds, 5);
  EXPECT_GE(b.closing_holds, 5);
  EXPECT_GE(a.rotate_poses, 5);
  EXPECT_GE(b.rotate_poses, 5);
  EXPECT_EQ(a.slide_stops, 2);
  EXPECT_EQ(b.slide_stops, 2);
  EXPECT_NEAR(a.sample_period, b.sample_period, 1e-6);

  for (std::size_t f = 0; f < 2; ++f) {
    for (std::size_t i = 0; i < 6; ++i) {
      const std::string where = "finger " + std::to_string(f + 1) + " axis " + std::to_string(i);
      // Noise: comparable (a sim/shared ratio) and within physics.md §2's range for both traces.
      expect_ratio(a.noise_free[f][i], b.noise_free[f][i], where + " noise in free air");
      expect_ratio(a.noise_hold[f][i], b.noise_hold[f][i], where + " noise in the holds");
      const double lo = i < 3 ? 0.02 : 3e-4;
      const double hi = i < 3 ? 0.05 : 1e-3;
      for (const Stats* s : {&a, &b}) {
        const char* which = s == &a ? " (sim)" : " (shared)";
        EXPECT_GE(s->noise_free[f][i], 0.9 * lo) << where << which;
        EXPECT_LE(s->noise_free[f][i], 1.1 * hi) << where << which;
        // The holds add nothing to the sensor noise: no load fluctuation beyond 20 % of it.
        EXPECT_LT(s->noise_hold[f][i], 1.2 * s->noise_free[f][i] + 1e-3 * (i < 3 ? 1 : 0.01))
            << where << which << " holds " << s->noise_hold[f][i] << " free air "
            << s->noise_free[f][i];
        // Offsets within physics.md §2's bounds.
        EXPECT_LE(std::abs(s->offset[f](static_cast<Eigen::Index>(i))), i < 3 ? 0.5 : 5e-3)
            << where << which << " offset";
      }
    }
    for (Eigen::Index i = 0; i < 2; ++i) {
      for (const Stats* s : {&a, &b}) {
        const double c_abs = std::abs(s->crosstalk[f](i));
        EXPECT_GE(c_abs, 0.01) << "finger " << f + 1 << " crosstalk "
                               << "xy"[i] << (s == &a ? " (sim)" : " (shared)");
        EXPECT_LE(c_abs, 0.05) << "finger " << f + 1 << " crosstalk "
                               << "xy"[i] << (s == &a ? " (sim)" : " (shared)");
      }
    }
  }
  expect_ratio(a.width_noise, b.width_noise, "width reading noise");
  ASSERT_EQ(a.grip_noise.has_value(), b.grip_noise.has_value());
  if (a.grip_noise && b.grip_noise) {
    expect_ratio(*a.grip_noise, *b.grip_noise, "grip reading noise");
  }
  expect_ratio(a.squeeze_force, b.squeeze_force, "largest closing force");
  expect_ratio(a.rotate_force, b.rotate_force, "rotate grip force");
  expect_ratio(a.slide_force, b.slide_force, "slide normal force");
  // Signs (physics.md §1): the fingers carry the weight, m g_g in the grasp frame at every pose,
  // ...
  EXPECT_LT(a.worst_weight_error, 0.1 * sim_truth.mass * kGravity);
  EXPECT_LT(b.worst_weight_error, 0.1 * shared_truth.mass * kGravity);
  // ... and after a slide stops each pad stays sheared at the Coulomb level against the motion.
  ASSERT_EQ(a.plateau_ratio.size(), 4u);
  ASSERT_EQ(b.plateau_ratio.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_LT(a.plateau_along[i], -0.9) << "sim stop/finger " << i;
    EXPECT_LT(b.plateau_along[i], -0.9) << "shared stop/finger " << i;
    EXPECT_NEAR(a.plateau_ratio[i], sim_truth.mu_k, 0.1) << "sim stop/finger " << i;
    EXPECT_NEAR(b.plateau_ratio[i], shared_truth.mu_k, 0.1) << "shared stop/finger " << i;
  }

  // The estimator (what `palpactl estimate` calls) on both traces, held to the same bounds.
  std::vector<Row> rows;
  const auto e_shared = estimation::estimate_trace(shared, shared_path.string());
  const auto e_sim = estimation::estimate_trace(sim, "palpa-sim");
  check_estimate(e_shared, shared_truth, false, rows);
  check_estimate(e_sim, sim_truth, true, rows);
  if (e_shared.pad && e_sim.pad) {
    EXPECT_EQ(e_shared.pad->model, e_sim.pad->model);
  }
  print_table(c.object, rows);
}

INSTANTIATE_TEST_SUITE_P(
    Objects, SimTraceSimilarity,
    ::testing::Values(Case{"resin_block", "resin_block.palpa.s101.jsonl", 101, true},
                      Case{"denkmit_m", "denkmit_m.palpa.s102.jsonl", 102, false},
                      Case{"finish", "finish.palpa.s104.jsonl", 104, false},
                      Case{"box_1", "box_1.palpa.s106.jsonl", 106, false},
                      Case{"ycb_005_tomato_soup_can", "ycb_005_tomato_soup_can.palpa.s111.jsonl",
                           111, false},
                      Case{"ycb_054_softball", "ycb_054_softball.palpa.s115.jsonl", 115, false}),
    case_name);

}  // namespace
}  // namespace palpa::sim
