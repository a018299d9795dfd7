#include "estimation/friction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace palpa::estimation {
namespace {

struct Mean {
  double value = 0.0;
  double var = 0.0;  // of the mean
  std::size_t n = 0;
};

template <class F>
Mean mean_of(std::size_t begin, std::size_t end, F&& f) {
  Mean m;
  if (end <= begin) {
    return m;
  }
  double sum = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    sum += f(i);
  }
  m.n = end - begin;
  m.value = sum / static_cast<double>(m.n);
  double sq = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    sq += std::pow(f(i) - m.value, 2);
  }
  m.var = m.n > 1 ? sq / static_cast<double>(m.n - 1) / static_cast<double>(m.n)
                  : std::numeric_limits<double>::infinity();
  return m;
}

struct StepRange {
  int step;
  std::size_t begin, end;  // indices into samples
};

}  // namespace

std::vector<SlideSample> slide_samples(const Trace& trace, const SensorCorrection& correction,
                                       const FrictionOptions& options) {
  std::vector<SlideSample> out;
  std::map<int, std::size_t> stop_index;  // step → sample index of its stop event
  for (const Event& e : trace.events) {
    if (e.kind == EventKind::kStop && e.step && !stop_index.count(*e.step)) {
      stop_index[*e.step] = e.sample_index;
    }
  }
  std::map<int, std::size_t> last_moving;
  for (std::size_t i = 0; i < trace.samples.size(); ++i) {
    const Sample& s = trace.samples[i];
    if (s.phase != Phase::kSlide) {
      continue;
    }
    const Wrench w1 = correction.apply(s.f1, 1);
    const Wrench w2 = correction.apply(s.f2, 2);
    SlideSample o;
    o.t = s.t;
    o.step = s.step;
    // Grasp frame: R_s2→g = diag(−1, 1, −1).
    o.tangential = Eigen::Vector2d(w1(0) - w2(0), w1(1) + w2(1));
    o.normal = -(w1(2) + w2(2));
    if (s.v) {
      o.velocity = Eigen::Vector2d(s.v->x(), s.v->y());
    }
    if (o.velocity.norm() > options.moving_speed) {
      last_moving[s.step] = i;
    }
    out.push_back(o);
  }
  // Second pass: mark the samples after each step's stop.
  std::size_t k = 0;
  for (std::size_t i = 0; i < trace.samples.size(); ++i) {
    const Sample& s = trace.samples[i];
    if (s.phase != Phase::kSlide) {
      continue;
    }
    SlideSample& o = out[k++];
    if (const auto it = stop_index.find(s.step); it != stop_index.end()) {
      o.after_stop = i >= it->second;
    } else if (const auto lm = last_moving.find(s.step); lm != last_moving.end()) {
      o.after_stop = i > lm->second;
    }
  }
  return out;
}

Result<FrictionEstimate> estimate_friction(const std::vector<SlideSample>& s, Method method,
                                           const FrictionOptions& options) {
  if (s.empty()) {
    return fail("no slide phase");
  }
  auto moving = [&](std::size_t i) { return s[i].velocity.norm() > options.moving_speed; };
  // The still hold before the first motion tares the tangential force (the grip's crosstalk and
  // drift since the free-air tare); the last samples before motion are left out.
  std::size_t first_motion = 0;
  while (first_motion < s.size() && !moving(first_motion)) {
    ++first_motion;
  }
  if (first_motion == s.size()) {
    return fail("slide: the fingers never moved");
  }
  const std::size_t hold_end = first_motion > 3 ? first_motion - 3 : 0;
  if (hold_end < 10) {
    return fail("slide: fewer than 10 still samples before the motion to tare the shear");
  }
  const Mean tare_x = mean_of(0, hold_end, [&](std::size_t i) { return s[i].tangential.x(); });
  const Mean tare_y = mean_of(0, hold_end, [&](std::size_t i) { return s[i].tangential.y(); });
  const Eigen::Vector2d tare(tare_x.value, tare_y.value);
  const double t_tare = 0.5 * (s[0].t + s[hold_end - 1].t);
  // Variance of the pair's offset (two fingers) along one axis after `seconds` of drift.
  auto drift_var = [&](double seconds) {
    return 2.0 * options.drift_force * options.drift_force * std::max(seconds, 0.0) / 60.0;
  };

  std::vector<StepRange> steps;
  for (std::size_t i = 0; i < s.size();) {
    std::size_t j = i;
    while (j < s.size() && s[j].step == s[i].step) {
      ++j;
    }
    steps.push_back({s[i].step, i, j});
    i = j;
  }

  struct StepResult {
    double speed = 0.0;
    double normal = 0.0;
    std::optional<double> mu_s;
    double mu_s_var = 0.0;
    Mean plateau;
    Mean sliding;
    Eigen::Vector2d direction = Eigen::Vector2d::Zero();  // of the force on the fingers
    double t_break = 0.0;                                 // s, last stick sample
    double t_plateau = 0.0;                               // s, middle of the plateau
    double t_sliding = 0.0;                               // s, middle of the steady sliding
  };
  std::vector<StepResult> results;
  for (const StepRange& st : steps) {
    StepResult r;
    Eigen::Vector2d v_sum = Eigen::Vector2d::Zero();
    std::size_t n_moving = 0;
    std::size_t stop = st.end;
    for (std::size_t i = st.begin; i < st.end; ++i) {
      if (s[i].after_stop) {
        stop = std::min(stop, i);
      } else if (moving(i)) {
        v_sum += s[i].velocity;
        ++n_moving;
      }
    }
    if (n_moving < 5) {
      continue;
    }
    const Eigen::Vector2d u = v_sum.normalized();
    r.direction = -u;  // friction on the fingers opposes their motion relative to the object
    auto ratio = [&](std::size_t i) {
      return (s[i].tangential - tare).dot(r.direction) / std::max(s[i].normal, 1e-9);
    };
    auto magnitude_ratio = [&](std::size_t i) {
      return (s[i].tangential - tare).norm() / std::max(s[i].normal, 1e-9);
    };
    r.normal = mean_of(st.begin, st.end, [&](std::size_t i) { return s[i].normal; }).value;
    if (r.normal < options.min_normal_force) {
      continue;
    }
    std::size_t motion_begin = st.begin;
    while (motion_begin < stop && !moving(motion_begin)) {
      ++motion_begin;
    }
    // Post-stop plateau.
    std::size_t plateau_begin = stop;
    while (plateau_begin < st.end &&
           s[plateau_begin].t <
               s[std::min(stop, st.end - 1)].t +
                   (method == Method::kThesis ? options.thesis_delay : options.plateau_skip)) {
      ++plateau_begin;
    }
    r.plateau = method == Method::kThesis ? mean_of(plateau_begin, st.end, magnitude_ratio)
                                          : mean_of(plateau_begin, st.end, ratio);
    if (plateau_begin < st.end) {
      r.t_plateau = 0.5 * (s[plateau_begin].t + s[st.end - 1].t);
    }
    // Break-away: the first peak of the ratio while moving, the one that rises from rest. A motion
    // that falters re-sticks the sliding contact and a later peak rises from the sliding level
    // (seen through palpa-sim when an FRI cycle holds the arm for a tick); its short ramp is not
    // the stick ramp, so the search ends at the first drop well beyond the noise.
    const double shear_sd =
        std::sqrt(static_cast<double>(tare_x.n) * std::max(tare_x.var, tare_y.var));
    const double drop = std::max(options.breakaway_drop, 8.0 * shear_sd / std::max(r.normal, 1e-9));
    std::size_t peak = motion_begin;
    for (std::size_t i = motion_begin; i < stop; ++i) {
      if (ratio(i) > ratio(peak)) {
        peak = i;
      } else if (ratio(i) < ratio(peak) - drop) {
        break;
      }
    }
    const double r_peak = ratio(peak);
    // Stick ramp: the contiguous samples before the peak above ramp_low·peak, fitted by a line in
    // t. The largest sample is not reliably the last one of the ramp (the ramp rises by little
    // more than the noise per sample at a slow speed), so the ramp is extended forward while the
    // samples stay on the line (within 4 residual stds; the drop to the sliding level is far
    // larger). Break-away lies uniformly within the sampling interval after the ramp's last
    // sample: μ_s = line(t_last) + slope·dt/2, variance + (slope·dt)²/12.
    std::size_t ramp_begin = peak;
    while (ramp_begin > motion_begin && ratio(ramp_begin - 1) > options.ramp_low * r_peak &&
           ratio(ramp_begin - 1) <= r_peak) {
      --ramp_begin;
    }
    // Running sums (t from the ramp's first sample) so that extending the ramp costs O(1).
    struct Ramp {
      double n = 0, st = 0, sr = 0, stt = 0, str = 0, srr = 0;
      void add(double t, double r) {
        n += 1;
        st += t;
        sr += r;
        stt += t * t;
        str += t * r;
        srr += r * r;
      }
    };
    struct Line {
      double at_last = 0.0, slope = 0.0, var_at_last = 0.0, noise_var = 0.0;
    };
    auto line_of = [](const Ramp& ramp, double t_last) {
      Line l;
      const double det = ramp.n * ramp.stt - ramp.st * ramp.st;
      l.slope = (ramp.n * ramp.str - ramp.st * ramp.sr) / det;
      const double a = (ramp.sr - l.slope * ramp.st) / ramp.n;  // line value at t = 0
      const double rss = ramp.srr - 2.0 * a * ramp.sr - 2.0 * l.slope * ramp.str + ramp.n * a * a +
                         2.0 * a * l.slope * ramp.st + l.slope * l.slope * ramp.stt;
      l.noise_var = std::max(rss, 0.0) / std::max(1.0, ramp.n - 2.0);
      l.at_last = a + l.slope * t_last;
      const double mean_t = ramp.st / ramp.n;
      const double sxx = ramp.stt - ramp.st * mean_t;
      l.var_at_last = l.noise_var * (1.0 / ramp.n + (t_last - mean_t) * (t_last - mean_t) / sxx);
      return l;
    };
    std::size_t last = peak;
    if (last - ramp_begin + 1 >= 4) {
      const double t_first = s[ramp_begin].t;
      Ramp ramp;
      for (std::size_t i = ramp_begin; i <= last; ++i) {
        ramp.add(s[i].t - t_first, ratio(i));
      }
      Line line = line_of(ramp, s[last].t - t_first);
      while (last + 1 < stop) {
        const double predicted = line.at_last + line.slope * (s[last + 1].t - s[last].t);
        if (std::abs(ratio(last + 1) - predicted) > 4.0 * std::sqrt(line.noise_var)) {
          break;
        }
        ++last;
        ramp.add(s[last].t - t_first, ratio(last));
        line = line_of(ramp, s[last].t - t_first);
      }
      const double dt = last + 1 < st.end ? s[last + 1].t - s[last].t : 0.0;
      r.mu_s = line.at_last + line.slope * dt / 2.0;
      r.t_break = s[last].t;
      // Offsets drifted since their tares: the normal force's scales the ratio, the shear's adds.
      r.mu_s_var = line.var_at_last + std::pow(line.slope * dt, 2) / 12.0 +
                   (*r.mu_s * *r.mu_s * drift_var(r.t_break) + drift_var(r.t_break - t_tare)) /
                       (r.normal * r.normal);
    } else if (peak > motion_begin || peak - ramp_begin + 1 >= 1) {
      r.mu_s = r_peak;
      r.mu_s_var = std::numeric_limits<double>::infinity();
    }
    // Steady sliding: from slide_skip after the break-away to the stop.
    std::size_t slide_begin = last + 1;
    while (slide_begin < stop && s[slide_begin].t < s[last].t + options.slide_skip) {
      ++slide_begin;
    }
    std::size_t slide_end = slide_begin;
    while (slide_end < stop && moving(slide_end)) {
      ++slide_end;
    }
    r.sliding = mean_of(slide_begin, slide_end, ratio);
    if (slide_begin < slide_end) {
      r.t_sliding = 0.5 * (s[slide_begin].t + s[slide_end - 1].t);
    }
    const Mean speed =
        mean_of(slide_begin, slide_end, [&](std::size_t i) { return s[i].velocity.norm(); });
    r.speed = speed.value;
    results.push_back(r);
  }
  if (results.empty()) {
    return fail("slide: no step with motion and enough normal force");
  }

  FrictionEstimate out;
  if (method == Method::kThesis) {
    for (const auto& r : results) {
      if (r.plateau.n > 1) {
        out.mu_s = r.plateau.value;
        out.mu_s_std = std::sqrt(r.plateau.var);
        break;
      }
    }
    if (!out.mu_s) {
      return fail("slide: no samples after the stop");
    }
    return out;
  }
  // μ_s: the slowest step with a break-away estimate.
  const StepResult* slowest = nullptr;
  for (const auto& r : results) {
    if (r.mu_s && (slowest == nullptr || r.speed < slowest->speed)) {
      slowest = &r;
    }
  }
  if (slowest != nullptr) {
    out.mu_s = slowest->mu_s;
    if (std::isfinite(slowest->mu_s_var)) {
      out.mu_s_std = std::sqrt(slowest->mu_s_var);
    }
  }
  // μ_k: mean of the plateaus; the tare's error enters each along that step's direction, so it
  // partly cancels between opposite directions. The shear's drift since the tare is taken as
  // independent between steps; the normal force's drift is common to all of them (one offset,
  // walked since t = 0) and scales μ_k.
  double sum = 0.0, var = 0.0, t_sum = 0.0, normal_sum = 0.0;
  Eigen::Vector2d dir_sum = Eigen::Vector2d::Zero();
  std::size_t n = 0;
  for (const auto& r : results) {
    if (r.plateau.n < 2) {
      continue;
    }
    sum += r.plateau.value;
    var += r.plateau.var + drift_var(r.t_plateau - t_tare) / (r.normal * r.normal);
    dir_sum += r.direction / r.normal;
    t_sum += r.t_plateau;
    normal_sum += r.normal;
    ++n;
  }
  if (n > 0) {
    const double nn = static_cast<double>(n);
    out.mu_k = sum / nn;
    const double tare_var = (dir_sum / nn).cwiseAbs2().dot(Eigen::Vector2d(tare_x.var, tare_y.var));
    const double normal = normal_sum / nn;
    const double normal_drift = *out.mu_k * *out.mu_k * drift_var(t_sum / nn) / (normal * normal);
    out.mu_k_std = std::sqrt(var / (nn * nn) + tare_var + normal_drift);
  }
  // σ: per step, the sliding level above the plateau is 2σv/F_n (σ per finger, two fingers).
  double wsum = 0.0, wsig = 0.0;
  std::size_t n_sigma = 0;
  for (const auto& r : results) {
    if (r.plateau.n < 2 || r.sliding.n < 2 || r.speed <= 0.0) {
      continue;
    }
    const double scale = r.normal / (2.0 * r.speed);
    const double sig = (r.sliding.value - r.plateau.value) * scale;
    // The shear's drift between sliding and plateau does not cancel in their difference.
    const double sig_var =
        (r.sliding.var + r.plateau.var +
         drift_var(std::abs(r.t_plateau - r.t_sliding)) / (r.normal * r.normal)) *
        scale * scale;
    wsum += 1.0 / sig_var;
    wsig += sig / sig_var;
    ++n_sigma;
  }
  if (n_sigma > 0 && wsum > 0.0) {
    out.sigma = wsig / wsum;
    out.sigma_std = std::sqrt(1.0 / wsum);
  }
  return out;
}

}  // namespace palpa::estimation
