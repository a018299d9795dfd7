#include "estimation/friction.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>

#include <Eigen/Cholesky>

#include "estimation/stiffness.hpp"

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

// Least squares of a polynomial of degree 0–2 in t on a contiguous run of samples, from prefix
// sums of the run's region (so that each of the change point's candidates costs O(1)). t is
// shifted and scaled to the region (O(1) values) for the normal equations' sake.
class PolySums {
 public:
  PolySums(std::size_t begin, std::size_t end, const std::function<double(std::size_t)>& t,
           const std::function<double(std::size_t)>& r)
      : begin_(begin), t0_(t(begin)), span_(std::max(t(end - 1) - t(begin), 1e-9)) {
    tp_.assign(end - begin + 1, {});
    tr_.assign(end - begin + 1, {});
    rr_.assign(end - begin + 1, 0.0);
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t k = i - begin;
      const double x = scaled(t(i));
      const double y = r(i);
      double xp = 1.0;
      for (std::size_t j = 0; j < 5; ++j) {
        tp_[k + 1][j] = tp_[k][j] + xp;
        if (j < 3) {
          tr_[k + 1][j] = tr_[k][j] + xp * y;
        }
        xp *= x;
      }
      rr_[k + 1] = rr_[k] + y * y;
    }
  }

  struct Fit {
    Eigen::Vector3d beta = Eigen::Vector3d::Zero();     // in scaled t
    Eigen::Matrix3d inverse = Eigen::Matrix3d::Zero();  // (XᵀX)⁻¹, scaled t
    double rss = 0.0;
    int parameters = 0;
  };

  // Degree `degree` on samples [a, b); nullopt where the normal equations are singular.
  std::optional<Fit> fit(std::size_t a, std::size_t b, int degree) const {
    const Eigen::Index p = Eigen::Index{degree} + 1;
    const std::size_t ka = a - begin_, kb = b - begin_;
    if (b <= a || kb - ka < static_cast<std::size_t>(p)) {
      return std::nullopt;
    }
    Eigen::MatrixXd n(p, p);
    Eigen::VectorXd v(p);
    for (Eigen::Index i = 0; i < p; ++i) {
      for (Eigen::Index j = 0; j < p; ++j) {
        const auto e = static_cast<std::size_t>(i + j);
        n(i, j) = tp_[kb][e] - tp_[ka][e];
      }
      v(i) = tr_[kb][static_cast<std::size_t>(i)] - tr_[ka][static_cast<std::size_t>(i)];
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(n);
    const auto d = ldlt.vectorD();
    if (ldlt.info() != Eigen::Success || !(d.minCoeff() > 1e-12 * d.cwiseAbs().maxCoeff())) {
      return std::nullopt;
    }
    Fit f;
    f.parameters = static_cast<int>(p);
    const Eigen::VectorXd beta = ldlt.solve(v);
    const Eigen::MatrixXd inv = ldlt.solve(Eigen::MatrixXd::Identity(p, p));
    f.beta.head(p) = beta;
    f.inverse.topLeftCorner(p, p) = inv;
    f.rss = std::max(0.0, (rr_[kb] - rr_[ka]) - beta.dot(v));
    return f;
  }

  double value(const Fit& f, double t) const {
    const double x = scaled(t);
    return f.beta(0) + f.beta(1) * x + f.beta(2) * x * x;
  }
  double slope(const Fit& f, double t) const {
    return (f.beta(1) + 2.0 * f.beta(2) * scaled(t)) / span_;
  }
  // Variance of value() per unit noise variance.
  double value_var(const Fit& f, double t) const {
    const double x = scaled(t);
    const Eigen::Vector3d row(1.0, x, x * x);
    return row.dot(f.inverse * row);
  }

 private:
  double scaled(double t) const { return (t - t0_) / span_; }
  std::size_t begin_;
  double t0_, span_;
  std::vector<std::array<double, 5>> tp_;
  std::vector<std::array<double, 3>> tr_;
  std::vector<double> rr_;
};

struct Breakaway {
  std::size_t last_stick = 0;
  double mu_s = 0.0;
  double var = 0.0;  // without the offsets' drift
};

// The break-away as the change point between the stick ramp (from `ramp_begin`) and the slip
// (to `region_end`), the ratio falling first at `drop_at`: every last stick sample b before the
// drop is a candidate, the stick ramp up to b fitted by a line — or a parabola where an F test
// shows the ramp is not straight (a pad whose shear stiffens or softens) — and the samples after
// it by a line (the sliding level, with whatever drift); the candidate with the least total
// residual wins. μ_s is the stick fit at the break, extrapolated half a sampling interval (the
// break lies uniformly between two samples). Its variance: the fit's at the break, the sampling
// phase's (slope·dt)²/12, and the spread of μ_s over the candidates weighted by their change-point
// likelihood exp(−Δrss/2σ²) (the uncertainty of the break-away time). Fails, saying why, where
// the ramp is too short or the drop is not significant.
Result<Breakaway> find_breakaway(std::size_t ramp_begin, std::size_t drop_at,
                                 std::size_t region_end,
                                 const std::function<double(std::size_t)>& t,
                                 const std::function<double(std::size_t)>& ratio,
                                 double significance, double curved_low) {
  constexpr std::size_t kMinStick = 4;
  if (drop_at < ramp_begin + kMinStick) {
    return fail("only " + std::to_string(drop_at - ramp_begin) +
                " samples on the stick ramp before the ratio drops (" + std::to_string(kMinStick) +
                " needed): no break-away");
  }
  const PolySums sums(ramp_begin, region_end, t, ratio);
  // The stick model, chosen once on the whole ramp up to the drop.
  int degree = 1;
  if (drop_at - ramp_begin >= 6) {
    const auto line = sums.fit(ramp_begin, drop_at, 1);
    const auto parabola = sums.fit(ramp_begin, drop_at, 2);
    const double dof = static_cast<double>(drop_at - ramp_begin) - 3.0;
    if (line && parabola && parabola->rss > 0.0 &&
        (line->rss - parabola->rss) / (parabola->rss / dof) > f_critical_one(dof, 1e-3)) {
      degree = 2;
    }
  }
  // A curved ramp is fitted only near its top (above curved_low of the peak): the parabola's bias
  // on what curvature is left grows with the cube of the ramp's length.
  std::size_t begin = ramp_begin;
  if (degree == 2) {
    double peak = ratio(ramp_begin);
    for (std::size_t i = ramp_begin; i < drop_at; ++i) {
      peak = std::max(peak, ratio(i));
    }
    while (begin + 8 < drop_at && ratio(begin) < curved_low * peak) {
      ++begin;
    }
  }
  struct Candidate {
    std::size_t b;
    double cost, mu_s, var_unit, slope, dt, jump, jump_var_unit;
  };
  std::vector<Candidate> candidates;
  const std::size_t min_b =
      begin + std::max<std::size_t>(kMinStick, static_cast<std::size_t>(degree) + 3) - 1;
  int slip_parameters = 0;
  for (std::size_t b = min_b; b < drop_at; ++b) {
    const auto stick = sums.fit(begin, b + 1, degree);
    const std::size_t n_slip = region_end - b - 1;
    const auto slip = sums.fit(b + 1, region_end, n_slip >= 3 ? 1 : 0);
    if (!stick || !slip) {
      continue;
    }
    slip_parameters = std::max(slip_parameters, slip->parameters);
    const double dt = t(b + 1) - t(b);
    const double slope = sums.slope(*stick, t(b));
    candidates.push_back({b, stick->rss + slip->rss, sums.value(*stick, t(b)) + slope * dt / 2.0,
                          sums.value_var(*stick, t(b)), slope, dt,
                          sums.value(*stick, t(b + 1)) - sums.value(*slip, t(b + 1)),
                          sums.value_var(*stick, t(b + 1)) + sums.value_var(*slip, t(b + 1))});
  }
  if (candidates.empty()) {
    return fail("the stick ramp cannot be fitted (too few distinct samples): no break-away");
  }
  const auto best = std::min_element(candidates.begin(), candidates.end(),
                                     [](const auto& a, const auto& b) { return a.cost < b.cost; });
  const double dof = static_cast<double>(region_end - begin) - degree - 1.0 - slip_parameters - 1.0;
  if (!(dof > 0.0)) {
    return fail("too few samples around the break-away to judge it");
  }
  const double noise_var = std::max(best->cost / dof, 1e-30);
  // The first slip sample must lie below the stick ramp's continuation by far more than the noise.
  const double jump_sd = std::sqrt(noise_var * (1.0 + best->jump_var_unit));
  if (!(best->jump > significance * jump_sd)) {
    return fail("no significant fall of the ratio from the stick ramp (" +
                std::to_string(best->jump / jump_sd) + " noise stds, " +
                std::to_string(significance) + " needed): no break-away");
  }
  double w_sum = 0.0, spread = 0.0;
  for (const auto& c : candidates) {
    const double w = std::exp(-(c.cost - best->cost) / (2.0 * noise_var));
    w_sum += w;
    spread += w * (c.mu_s - best->mu_s) * (c.mu_s - best->mu_s);
  }
  Breakaway out;
  out.last_stick = best->b;
  out.mu_s = best->mu_s;
  out.var =
      noise_var * best->var_unit + std::pow(best->slope * best->dt, 2) / 12.0 + spread / w_sum;
  return out;
}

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
                                           const FrictionOptions& options,
                                           std::vector<std::string>* warnings) {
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
  // Variance of the pair's offset (two fingers) along one axis after `seconds` of drift, at the
  // mean square of the sensor's unknown rate (FrictionOptions::drift_rate_spread).
  auto drift_var = [&](double seconds) {
    const double mean_square_rate =
        options.drift_force * options.drift_force *
        (1.0 + options.drift_rate_spread * options.drift_rate_spread / 3.0);
    return 2.0 * mean_square_rate * std::max(seconds, 0.0) / 60.0;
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
    std::string no_breakaway;                             // why mu_s is empty, where it is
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
    std::size_t drop_at = peak;
    while (drop_at < stop && !(ratio(drop_at) < r_peak - drop)) {
      ++drop_at;
    }
    // Stick ramp: the contiguous samples before the peak above ramp_low·peak.
    std::size_t ramp_begin = peak;
    while (ramp_begin > motion_begin && ratio(ramp_begin - 1) > options.ramp_low * r_peak &&
           ratio(ramp_begin - 1) <= r_peak) {
      --ramp_begin;
    }
    std::size_t last = peak;  // last stick sample
    if (drop_at == stop) {
      r.no_breakaway = "step " + std::to_string(st.step) +
                       ": the ratio never fell from its stick ramp to a sliding level before the "
                       "stop (no break-away)";
    } else {
      const std::size_t region_end = std::min(stop, drop_at + options.slip_samples);
      const auto b = find_breakaway(
          ramp_begin, drop_at, region_end, [&](std::size_t i) { return s[i].t; }, ratio,
          options.breakaway_significance, options.curved_ramp_low);
      if (!b) {
        r.no_breakaway = "step " + std::to_string(st.step) + ": " + b.error().message;
      } else {
        last = b->last_stick;
        r.mu_s = b->mu_s;
        r.t_break = s[last].t;
        // Offsets drifted since their tares: the normal force's scales the ratio, the shear's adds.
        r.mu_s_var =
            b->var + (b->mu_s * b->mu_s * drift_var(r.t_break) + drift_var(r.t_break - t_tare)) /
                         (r.normal * r.normal);
      }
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
  // μ_s: the slowest step with a break-away estimate; null, with the steps' reasons, where none
  // has one.
  const StepResult* slowest = nullptr;
  for (const auto& r : results) {
    if (r.mu_s && (slowest == nullptr || r.speed < slowest->speed)) {
      slowest = &r;
    }
  }
  if (slowest != nullptr) {
    out.mu_s = slowest->mu_s;
    out.mu_s_std = std::sqrt(slowest->mu_s_var);
  } else if (warnings != nullptr) {
    std::string why = "mu_s: no break-away found";
    for (const auto& r : results) {
      why += "; " + r.no_breakaway;
    }
    warnings->push_back(why);
  }
  // μ_k: mean of the plateaus; the tare's error enters each along that step's direction, so it
  // partly cancels between opposite directions. The shear's drift since the tare is taken as
  // independent between steps; the normal force's drift is common to all of them (one offset,
  // walked since t = 0) and scales μ_k.
  // The plateaus of slides in different directions and at different speeds differ by more than
  // their noise where the contact is not the model's (a direction-dependent shear crosstalk, a
  // plateau that keeps part of the viscous level): their scatter about the mean, χ² on n − 1
  // degrees of freedom, widens the independent part of the variance where it exceeds 1 (Birge).
  double sum = 0.0, var = 0.0, t_sum = 0.0, normal_sum = 0.0;
  Eigen::Vector2d dir_sum = Eigen::Vector2d::Zero();
  struct Plateau {
    double value, var;
    Eigen::Vector2d lever;  // d/F_n: how the tare's error enters it
  };
  std::vector<Plateau> plateaus;
  std::size_t n = 0;
  for (const auto& r : results) {
    if (r.plateau.n < 2) {
      continue;
    }
    const double v = r.plateau.var + drift_var(r.t_plateau - t_tare) / (r.normal * r.normal);
    sum += r.plateau.value;
    var += v;
    plateaus.push_back({r.plateau.value, v, r.direction / r.normal});
    dir_sum += r.direction / r.normal;
    t_sum += r.t_plateau;
    normal_sum += r.normal;
    ++n;
  }
  if (n > 0) {
    const double nn = static_cast<double>(n);
    out.mu_k = sum / nn;
    if (n > 1) {
      // χ² about their generalised-LS mean with the plateaus' full covariance: the tare's error
      // is common to them (opposite directions see it with opposite signs).
      const auto np = static_cast<Eigen::Index>(n);
      Eigen::MatrixXd cov(np, np);
      Eigen::VectorXd values(np);
      const Eigen::Vector2d tare_vars(tare_x.var, tare_y.var);
      for (Eigen::Index i = 0; i < np; ++i) {
        const auto& pi = plateaus[static_cast<std::size_t>(i)];
        values(i) = pi.value;
        for (Eigen::Index j = 0; j < np; ++j) {
          const auto& pj = plateaus[static_cast<std::size_t>(j)];
          cov(i, j) = pi.lever.cwiseProduct(pj.lever).dot(tare_vars) + (i == j ? pi.var : 0.0);
        }
      }
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(cov);
      if (ldlt.info() == Eigen::Success) {
        const Eigen::VectorXd ones = Eigen::VectorXd::Ones(np);
        const Eigen::VectorXd w = ldlt.solve(ones);
        const double gls = w.dot(values) / w.dot(ones);
        const Eigen::VectorXd r = values - gls * ones;
        const double chi2 = r.dot(ldlt.solve(r));
        var *= std::max(1.0, chi2 / (nn - 1.0));
      }
    }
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
