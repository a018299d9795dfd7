#include "estimation/estimate_trace.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "estimation/pose_set.hpp"

namespace palpa::estimation {
namespace {

bool has_phase(const Trace& trace, Phase phase) {
  return std::any_of(trace.samples.begin(), trace.samples.end(),
                     [phase](const Sample& s) { return s.phase == phase; });
}

// Variance of each finger's Fz→Fx, Fz→Fy crosstalk slope (calibrate_crosstalk, same samples) from
// the residual scatter of its regression. The residuals are far from white (steps, drift): the
// variance is widened by (1 + ρ)/(1 − ρ), ρ their lag-one autocorrelation.
std::array<Eigen::Vector2d, 2> crosstalk_variance(const Trace& trace, const SensorCorrection& c) {
  std::array<Eigen::Vector2d, 2> out{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  for (std::size_t fi = 0; fi < 2; ++fi) {
    std::vector<Wrench> w;
    for (const Sample& s : trace.samples) {
      if (s.phase == Phase::kSqueeze || s.phase == Phase::kPadCalibration) {
        w.push_back((fi == 0 ? s.f1 : s.f2) - c.offset[fi]);
      }
    }
    if (w.size() < 10) {
      continue;
    }
    const double n = static_cast<double>(w.size());
    Wrench mean = Wrench::Zero();
    for (const auto& x : w) {
      mean += x / n;
    }
    double szz = 0.0;
    for (const auto& x : w) {
      szz += (x(2) - mean(2)) * (x(2) - mean(2));
    }
    for (Eigen::Index a = 0; a < 2; ++a) {
      const double slope = c.crosstalk[fi](a);
      double ss = 0.0, lag = 0.0, previous = 0.0;
      for (std::size_t i = 0; i < w.size(); ++i) {
        const double r = (w[i](a) - mean(a)) - slope * (w[i](2) - mean(2));
        ss += r * r;
        lag += i > 0 ? r * previous : 0.0;
        previous = r;
      }
      const double rho = ss > 0.0 ? std::clamp(lag / ss, 0.0, 0.99) : 0.0;
      out[fi](a) = szz > 0.0 ? ss / (n - 2.0) / szz * (1.0 + rho) / (1.0 - rho) : 0.0;
    }
  }
  return out;
}

}  // namespace

Estimate estimate_trace(const Trace& trace, const std::string& name,
                        const EstimationOptions& options) {
  return estimate_trace_detailed(trace, name, options).estimate;
}

TraceEstimation estimate_trace_detailed(const Trace& trace, const std::string& name,
                                        const EstimationOptions& options) {
  TraceEstimation out;
  Estimate& e = out.estimate;
  e.trace = name;
  e.label = trace.header.label;
  e.method = options.method;
  const bool palpa = options.method == Method::kPalpa;

  SensorCorrection correction;
  if (auto tare = free_air_tare(trace)) {
    correction = *tare;
  } else {
    e.warnings.push_back(tare.error().message + "; the raw sensor offsets stay in every estimate");
  }
  if (palpa && !calibrate_crosstalk(trace, correction)) {
    e.warnings.push_back(
        "no squeeze or pad_calibration phase with enough normal force: Fz crosstalk not "
        "calibrated");
  }
  const int contact_samples = palpa ? 2 : 1;
  const auto contact =
      detect_contact_width(trace, correction, options.contact_threshold, contact_samples);
  out.contact_width = contact;

  // Pad model: the trace's own calibration where it has one, else the header's.
  std::optional<PadEstimate> pad;
  if (has_phase(trace, Phase::kPadCalibration)) {
    out.pad_steps = step_means(trace, Phase::kPadCalibration, correction, options.settling);
    if (auto fit = fit_pad_model(out.pad_steps, options.method, contact, options.pad)) {
      pad = fit->pad;
      e.warnings.insert(e.warnings.end(), fit->warnings.begin(), fit->warnings.end());
      out.pad_fit = *fit;
    } else {
      e.warnings.push_back(fit.error().message);
    }
  }
  if (!pad && trace.header.pad) {
    pad = trace.header.pad;
  }
  e.pad = pad;
  if (!pad) {
    e.warnings.push_back("no pad model (no pad_calibration phase, none in the header)");
  }

  if (has_phase(trace, Phase::kSqueeze)) {
    if (!pad) {
      e.warnings.push_back("stiffness: no pad model to subtract");
    } else {
      out.squeeze_steps = step_means(trace, Phase::kSqueeze, correction, options.settling);
      if (auto fit =
              fit_stiffness(out.squeeze_steps, *pad, options.method, contact, options.stiffness)) {
        e.stiffness = fit->estimate;
        e.warnings.insert(e.warnings.end(), fit->warnings.begin(), fit->warnings.end());
      } else {
        e.warnings.push_back(fit.error().message);
      }
    }
  } else if (has_phase(trace, Phase::kPadCalibration)) {
    // The pad calibration is made on a rigid body by definition (physics.md §3.2).
    e.stiffness = StiffnessEstimate{};
  } else {
    e.warnings.push_back("stiffness: no squeeze phase");
  }

  if (has_phase(trace, Phase::kRotate)) {
    if (!palpa && pose_set_of(trace) != PoseSet::kThesis) {
      // The thesis's mass/COM method is its baseline only on its own poses (physics.md §3.1,
      // pose_set.hpp); on others its numbers compare nothing the thesis did.
      e.warnings.push_back(
          "thesis method: the rotate poses are not the thesis's (0-10 deg about one axis): mass "
          "and COM are not the thesis baseline");
    }
    auto poses = rotate_pose_means(trace, correction, options.settling);
    if (poses) {
      out.poses = *poses;
    }
    if (!poses) {
      e.warnings.push_back(poses.error().message);
    } else if (auto fit = fit_mass_com(*poses, options.method, options.mass_com)) {
      // The crosstalk slopes from the squeeze are estimates too: their variance reaches mass and
      // COM to first order, (∂x/∂c)² var(c) for each finger's two slopes (refits with a slope
      // moved by its std), and observability is judged on the widened spread.
      if (palpa && correction.crosstalk_samples > 0) {
        const auto var = crosstalk_variance(trace, correction);
        double mass_var = fit->mass_std * fit->mass_std;
        Eigen::Vector3d com_var = fit->com_std.cwiseAbs2();
        // Refits with the slopes moved by `step` (finger 1 first, per sensor axis); adds
        // (∂x/∂h)² v for the move's variance v.
        const auto add_slope_term = [&](const std::array<Eigen::Vector2d, 2>& step, double v) {
          const double h = std::max(std::sqrt(v), 1e-6);
          SensorCorrection moved = correction;
          for (std::size_t fi = 0; fi < 2; ++fi) {
            moved.crosstalk[fi] += h * step[fi];
          }
          const auto moved_poses = rotate_pose_means(trace, moved, options.settling);
          if (!moved_poses) {
            return;
          }
          const auto other = fit_mass_com(*moved_poses, options.method, options.mass_com);
          if (!other) {
            return;
          }
          mass_var += std::pow((other->mass - fit->mass) / h, 2) * v;
          com_var += ((other->com - fit->com) / h).cwiseAbs2() * v;
        };
        // The regressions' own scatter: independent between fingers and axes.
        for (std::size_t fi = 0; fi < 2; ++fi) {
          for (Eigen::Index a = 0; a < 2; ++a) {
            std::array<Eigen::Vector2d, 2> step{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
            step[fi](a) = 1.0;
            add_slope_term(step, var[fi](a));
          }
        }
        // The support's shear during the squeeze: one grasp-frame vector s·F_grip on both fingers
        // (MassComOptions::support_shear), calibrated as crosstalk. Finger 1's sensor axes are the
        // grasp's, finger 2's x and z are flipped (frames.cpp): its slope error is −s on finger
        // 1 and (s_x, −s_y) on finger 2, one term per grasp axis moving both fingers together.
        const double shear_var = support_shear_axis_variance(options.mass_com.support_shear);
        add_slope_term({Eigen::Vector2d(-1.0, 0.0), Eigen::Vector2d(1.0, 0.0)}, shear_var);
        add_slope_term({Eigen::Vector2d(0.0, -1.0), Eigen::Vector2d(0.0, -1.0)}, shear_var);
        // The force-into-moment crosstalk left after calibration (MassComOptions): each finger
        // carries half the pair's force F, so the moments gain M·F with M the mean of the two
        // fingers' 3×3 blocks in grasp axes, each entry of variance bound²/6 (two uniform
        // entries of variance bound²/3, halved). How each entry reaches mass and COM depends on
        // the poses (a constant moment is the bias b_τ): refits with one entry moved at a time.
        const double lever_var = std::pow(options.mass_com.moment_crosstalk_lever, 2) / 6.0;
        const double lever_step = std::max(options.mass_com.moment_crosstalk_lever, 1e-9);
        for (Eigen::Index row = 0; row < 3; ++row) {
          for (Eigen::Index col = 0; col < 3; ++col) {
            std::vector<PoseMean> moved = *poses;
            for (auto& pose : moved) {
              pose.wrench(3 + row) += lever_step * pose.wrench(col);
            }
            const auto other = fit_mass_com(moved, options.method, options.mass_com);
            if (!other) {
              continue;
            }
            mass_var += std::pow((other->mass - fit->mass) / lever_step, 2) * lever_var;
            com_var += ((other->com - fit->com) / lever_step).cwiseAbs2() * lever_var;
          }
        }
        fit->mass_std = std::sqrt(mass_var);
        fit->com_std = com_var.cwiseSqrt();
        for (std::size_t i = 0; i < 3; ++i) {
          fit->observable[i] =
              fit->com_std(static_cast<Eigen::Index>(i)) <= options.mass_com.com_std_bound;
        }
      }
      // A COM that moved between the poses has no one value in the grasp frame: the components
      // across the grasp line (a pivot about it turns them) are withheld, with what showed it.
      if (palpa && fit->com_moved) {
        fit->observable[0] = false;
        fit->observable[1] = false;
        e.warnings.push_back(
            "com: the rotate poses' moments misfit one centre of mass " +
            std::to_string(fit->moment_chi2_per_row / std::max(fit->force_chi2_per_row, 1.0)) +
            " times worse per row than their forces misfit one weight (moment chi2/row " +
            std::to_string(fit->moment_chi2_per_row) +
            "): the object pivots about the grasp line or slips in the grasp; com x and y are "
            "not reported, raise the grip force or keep the poses' moment about the grasp line "
            "small");
      }
      out.mass_com = *fit;
      e.mass = MassEstimate{fit->mass, fit->mass_std};
      ComEstimate com;
      for (std::size_t i = 0; i < 3; ++i) {
        const auto k = static_cast<Eigen::Index>(i);
        com.std[i] = fit->com_std(k);
        com.observable[i] = fit->observable[i];
        if (fit->observable[i]) {
          com.value[i] = fit->com(k);
        } else if (!(palpa && fit->com_moved && i < 2)) {  // that one has its warning above
          e.warnings.push_back(std::string("com ") + "xyz"[i] +
                               ": not observable from these poses (std " +
                               std::to_string(fit->com_std(k) * 1e3) + " mm above the bound of " +
                               std::to_string(options.mass_com.com_std_bound * 1e3) + " mm)");
        }
      }
      e.com = com;
      e.condition_number = fit->condition_number;
      if (fit->mass <= 0.0) {
        e.warnings.push_back("mass: not positive; check the sign of gravity and the sensor wrench");
      }
    } else {
      e.warnings.push_back(fit.error().message);
    }
  } else {
    e.warnings.push_back("mass, com: no rotate phase");
  }

  if (has_phase(trace, Phase::kSlide)) {
    out.slide = slide_samples(trace, correction, options.friction);
    if (auto friction =
            estimate_friction(out.slide, options.method, options.friction, &e.warnings)) {
      e.friction = *friction;
      if (!palpa) {
        e.warnings.push_back("thesis method: μ_k and σ are not estimated");
      }
    } else {
      e.warnings.push_back(friction.error().message);
    }
  } else {
    e.warnings.push_back("friction: no slide phase");
  }
  out.correction = correction;
  return out;
}

}  // namespace palpa::estimation
