// Closing steps (phases `pad_calibration` and `squeeze`) and the pad model of physics.md §3.2:
// f = k·Δⁿ for the pair of pads, fitted on a rigid object.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "estimation/estimate.hpp"
#include "estimation/frames.hpp"
#include "estimation/settling.hpp"
#include "estimation/trace.hpp"
#include "palpa/result.hpp"

namespace palpa::estimation {

// One closing step, averaged over its settled samples.
struct StepMean {
  double width = 0.0;      // m
  double force = 0.0;      // N, grip force (mean tared normal force of both fingers)
  double force_var = 0.0;  // N², variance of `force` (pooled noise / samples)
  std::size_t samples = 0;
  // s: when the step began (its first sample) and the averaged window [window_begin, window_end];
  // the contact's creep during the hold is propagated from them (stiffness.hpp). All 0 where the
  // steps carry no timing (synthetic steps).
  double step_begin = 0.0;
  double window_begin = 0.0;
  double window_end = 0.0;
};

std::vector<StepMean> step_means(const Trace& trace, Phase phase,
                                 const SensorCorrection& correction,
                                 const SettlingOptions& settling = {});

// Width where the grip force first exceeds `threshold` on `consecutive` samples in a row (samples
// of the approach and closing phases in file order). The thesis uses one sample; palpa two.
std::optional<double> detect_contact_width(const Trace& trace, const SensorCorrection& correction,
                                           double threshold = 0.10, int consecutive = 2);

// Compression of the pair of pads at grip force f: (f/k)^(1/n), 0 for f <= 0.
double pad_compression(const PadEstimate& pad, double force);

struct PadFitOptions {
  double min_force = 0.05;  // N: steps below are taken as not yet in contact
  // The pads' exponent the rigidity check assumes (series_compliance): palpad's explorer.pad_n.
  double series_exponent = 2.0;
  // palpa: the free exponent is kept only where it differs from 2 by more than this many stds.
  // 4 stds: a quadratic pad is taken for a power law in 1 calibration out of ~16000 (normal
  // tails); at 3 it was 1 in 370, and the k of a power law is not comparable with a quadratic k.
  double exponent_significance = 4.0;
};

// palpa: what the closing steps of a pad calibration took up beyond the pads. The object of a pad
// calibration must be rigid (physics.md §3.2): every step's closing is the pads' compression alone.
// A compliant object adds its own, in series; fitted as w = w0 − a·f^(1/n) − c·f with the pads'
// exponent n known (PadFitOptions::series_exponent), linear in (w0, a, c). c is the compliance in
// series with the pads (m/N; ≈ 0 for a rigid object, 1/k for a linear object of stiffness k).
struct SeriesCompliance {
  double compliance = 0.0;      // m/N
  double compliance_std = 0.0;  // m/N, from the residuals
  double force = 0.0;           // N, the largest step's grip force
  double compression = 0.0;     // m, compliance · force: what the object took up at that force
  double closure = 0.0;         // m, the whole closing from contact at that force
};
std::optional<SeriesCompliance> series_compliance(const std::vector<StepMean>& steps,
                                                  const PadFitOptions& options = {});

struct PadFit {
  PadEstimate pad;
  std::optional<SeriesCompliance> series;  // palpa only: the object's own share (a rigidity check)
  double contact_width = 0.0;
  std::optional<double> contact_width_std;
  double chi2_per_dof = 0.0;
  std::vector<std::string> warnings;  // a fit that did not converge, a test that could not run
};

// palpa: contact width, k (and n) by least squares, spread from the fit. thesis: f = k·Δ² through
// the origin with Δ measured from `thesis_contact_width` (the single-sample threshold crossing).
Result<PadFit> fit_pad_model(const std::vector<StepMean>& steps, Method method,
                             std::optional<double> thesis_contact_width,
                             const PadFitOptions& options = {});

}  // namespace palpa::estimation
