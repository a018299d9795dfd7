#include "tools/palpactl/run_report.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "estimation/estimate_json.hpp"
#include "estimation/frames.hpp"
#include "estimation/pad_model.hpp"
#include "estimation/stiffness.hpp"
#include "tools/palpactl/json_field.hpp"
#include "tools/palpactl/spread_precision.hpp"
#include "tools/palpactl/svg_plot.hpp"

namespace palpactl {
namespace {

namespace est = palpa::estimation;
using nlohmann::json;
using svg::escape;

constexpr int kHalf = 570;  // a plot in the two-column grid
constexpr int kFull = 1150;
constexpr int kHeight = 320;
constexpr int kEmptyHeight = 110;             // a section with nothing to plot
constexpr std::size_t kMaxLinePoints = 1200;  // per line, after min/max decimation
constexpr const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"};
constexpr const char* kBandColours[] = {"#e8f0fb", "#fdf0e2", "#e9f6e9", "#f6e9f6", "#f4f4e4"};

const json& null_json() {
  static const json null_value;
  return null_value;
}
const json& run_of(const ReportInput& in) {
  return in.run != nullptr ? *in.run : null_json();
}
const json& truth_of(const ReportInput& in) {
  return in.truth != nullptr ? *in.truth : null_json();
}

std::string general(double v, int digits = 4) {
  if (!std::isfinite(v)) {
    return "n/a";
  }
  std::ostringstream out;
  out << std::setprecision(digits) << v;
  return out.str();
}

// Value ± spread at the precision the spread justifies (spread_precision.hpp), else the value.
std::string value_text(const std::optional<double>& v, const std::optional<double>& s,
                       double scale = 1.0) {
  if (!v) {
    return "—";
  }
  if (s) {
    if (auto text = with_spread(*v * scale, *s * scale)) {
      return *text;
    }
  }
  return general(*v * scale, 5);
}

std::optional<double> truth_number(const json& truth, std::string_view key) {
  const double v = number_or(truth, key, std::nan(""));
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

std::optional<double> truth_at(const json& truth, std::string_view key, std::size_t i) {
  const json* a = member(truth, key);
  if (a == nullptr || !a->is_array() || a->size() <= i || !(*a)[i].is_number()) {
    return std::nullopt;
  }
  const double v = (*a)[i].get<double>();
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

std::optional<double> truth_sub(const json& truth, std::string_view object, std::string_view key) {
  const json* o = member(truth, object);
  return o == nullptr ? std::nullopt : truth_number(*o, key);
}

// Keeps each bucket's first, lowest and highest point in time order: the peaks survive.
void decimate(const std::vector<double>& t, const std::vector<double>& y, std::vector<double>& tx,
              std::vector<double>& ty) {
  const std::size_t n = std::min(t.size(), y.size());
  if (n <= kMaxLinePoints) {
    tx.assign(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(n));
    ty.assign(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(n));
    return;
  }
  const std::size_t bucket = (n * 3 + kMaxLinePoints - 1) / kMaxLinePoints;
  for (std::size_t b = 0; b < n; b += bucket) {
    const std::size_t e = std::min(n, b + bucket);
    // The bucket's first finite value starts the search (a NaN compares false with all).
    std::size_t lo = b;
    while (lo + 1 < e && !std::isfinite(y[lo])) {
      ++lo;
    }
    std::size_t hi = lo;
    for (std::size_t i = lo; i < e; ++i) {
      if (y[i] < y[lo]) {
        lo = i;
      }
      if (y[i] > y[hi]) {
        hi = i;
      }
    }
    std::vector<std::size_t> keep{b, lo, hi};
    std::sort(keep.begin(), keep.end());
    keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
    for (const std::size_t i : keep) {
      tx.push_back(t[i]);
      ty.push_back(y[i]);
    }
  }
}

// The phases as shaded spans: each run of consecutive samples of one phase.
std::vector<svg::Band> phase_bands(const est::Trace& trace) {
  std::vector<svg::Band> out;
  std::size_t colour = 0;
  for (std::size_t i = 0; i < trace.samples.size();) {
    std::size_t j = i;
    while (j + 1 < trace.samples.size() && trace.samples[j + 1].phase == trace.samples[i].phase) {
      ++j;
    }
    out.push_back({trace.samples[i].t, trace.samples[j].t, est::to_string(trace.samples[i].phase),
                   kBandColours[colour++ % std::size(kBandColours)]});
    i = j + 1;
  }
  return out;
}

class Page {
 public:
  void section(const char* id, const std::string& title) {
    close();
    out_ << "<section id=\"" << id << "\"><h2>" << escape(title) << "</h2>\n";
    open_ = true;
  }
  void close() {
    if (open_) {
      out_ << "</section>\n";
      open_ = false;
    }
  }
  void para(const std::string& text, const char* cls = "note") {
    out_ << "<p class=\"" << cls << "\">" << escape(text) << "</p>\n";
  }
  void figure(const std::string& svg_text) { out_ << "<figure>" << svg_text << "</figure>\n"; }
  void grid_open() { out_ << "<div class=\"grid\">\n"; }
  void grid_close() { out_ << "</div>\n"; }
  std::ostringstream& raw() { return out_; }
  std::string take() {
    close();
    return out_.str();
  }

 private:
  std::ostringstream out_;
  bool open_ = false;
};

constexpr const char* kStyle =
    "body{font-family:sans-serif;margin:16px auto;max-width:1170px;color:#222;background:#fff}"
    "h1{font-size:22px;margin:4px 0 12px}h2{font-size:18px;border-bottom:1px solid #ccc;"
    "padding-bottom:3px;margin-top:26px}table{border-collapse:collapse;font-size:14px}"
    "td,th{border:1px solid #ccc;padding:3px 9px;text-align:left;vertical-align:top}"
    "th{background:#f3f3f3}td.num{font-variant-numeric:tabular-nums}"
    ".grid{display:flex;flex-wrap:wrap;gap:10px}figure{margin:0}"
    "p.note{color:#555;font-size:13px;margin:6px 0}ul.warnings{margin:0;padding-left:18px}"
    ".status-finished{color:#176317}.status-aborted,.status-interrupted{color:#a01010}";

// --- header ---------------------------------------------------------------------------------

void header_section(Page& page, const ReportInput& in, const est::Estimate& e) {
  const json& run = run_of(in);
  const bool is_run = run.is_object();
  page.section("header", "Run");
  std::ostringstream& o = page.raw();
  const auto row = [&o](const std::string& key, const std::string& value,
                        const std::string& cls = {}) {
    o << "<tr><th>" << escape(key) << "</th><td" << (cls.empty() ? "" : " class=\"" + cls + "\"")
      << ">" << escape(value) << "</td></tr>\n";
  };
  o << "<table>\n";
  row(is_run ? "run" : "trace", in.name);
  std::string object = string_or(run, "label");
  if (object.empty() && in.trace != nullptr && in.trace->header.label) {
    object = *in.trace->header.label;
  }
  row("object", object.empty() ? "— (no label given)" : object);
  const json* recognition = member(run, "recognition");
  if (recognition != nullptr && recognition->is_object()) {
    row("recognised as", bool_or(*recognition, "unknown", false)
                             ? "unknown"
                             : string_or(*recognition, "label", "—"));
  } else {
    row("recognised as", "— (no recognition result)");
  }
  if (is_run) {
    const std::string ended = string_or(run, "ended");
    row("date", string_or(run, "started", "—") + (ended.empty() ? "" : " – " + ended));
    const std::string status = string_or(run, "status", "—");
    // The class names only known statuses: the text is palpad's, the attribute is ours.
    const bool known = status == "finished" || status == "aborted" || status == "interrupted" ||
                       status == "running";
    row("status", status, known ? "status-" + status : "");
    row("reason", string_or(run, "reason", "—"));
    row("capture", string_or(run, "capture", "—"));
    // palpad keeps the run's configuration in its store; its `run` answer names it by its SHA-256
    // (configuration_digest; null for a run stored without one, none from an older palpad).
    row("configuration digest", string_or(run, "configuration_digest", "— (none stored)"));
  } else {
    row("date", in.trace != nullptr && in.trace->header.created ? *in.trace->header.created
                                                                : "— (not in the trace header)");
    row("status", "trace file, estimated offline");
    row("reason", "—");
    row("configuration digest", "— (a trace file carries no configuration)");
  }
  if (in.trace != nullptr) {
    row("trace source", in.trace->header.source.value_or("—"));
    row("samples, events",
        std::to_string(in.trace->samples.size()) + ", " + std::to_string(in.trace->events.size()));
  }
  row("method", est::to_string(e.method));
  o << "<tr><th>warnings</th><td>";
  if (e.warnings.empty()) {
    o << "none";
  } else {
    o << "<ul class=\"warnings\">";
    for (const auto& w : e.warnings) {
      o << "<li>" << escape(w) << "</li>";
    }
    o << "</ul>";
  }
  o << "</td></tr>\n</table>\n";
}

// --- estimates --------------------------------------------------------------------------------

void estimates_section(Page& page, const ReportInput& in, const est::Estimate& e,
                       const std::string& source_note) {
  page.section("estimates", "Estimates");
  const json& t = truth_of(in);
  const bool with_truth = t.is_object();
  std::ostringstream& o = page.raw();
  o << "<table>\n<tr><th>quantity</th><th>estimate ± spread</th>"
    << (with_truth ? "<th>truth</th>" : "") << "<th>unit</th></tr>\n";
  const auto row = [&](const std::string& name, const std::string& value,
                       const std::optional<double>& truth, const std::string& unit,
                       double truth_scale = 1.0) {
    o << "<tr><td>" << escape(name) << "</td><td class=\"num\">" << escape(value) << "</td>";
    if (with_truth) {
      o << "<td class=\"num\">" << escape(truth ? general(*truth * truth_scale, 5) : "—")
        << "</td>";
    }
    o << "<td>" << escape(unit) << "</td></tr>\n";
  };
  row("mass", e.mass ? value_text(e.mass->value, e.mass->std) : "—", truth_number(t, "mass"), "kg");
  for (std::size_t i = 0; i < 3; ++i) {
    std::string v = "—";
    if (e.com) {
      v = e.com->value[i] ? value_text(e.com->value[i], e.com->std[i], 1e3)
                          : "not observable (± " + spread_text(e.com->std[i] * 1e3) + ")";
    }
    row(std::string("COM ") + "xyz"[i], v, truth_at(t, "com", i), "mm", 1e3);
  }
  row("condition number", e.condition_number ? general(*e.condition_number, 3) : "—", std::nullopt,
      "");
  if (e.pad) {
    row("pad k (" + e.pad->model + ")", value_text(e.pad->k, e.pad->std), truth_sub(t, "pad", "k"),
        "N/m^n");
    row("pad n", value_text(e.pad->n, e.pad->n_std), truth_sub(t, "pad", "n"), "");
  } else {
    row("pad", "—", std::nullopt, "");
  }
  if (e.stiffness) {
    const json* ts = member(t, "stiffness");
    const std::string truth_model = ts != nullptr ? string_or(*ts, "model", "—") : "—";
    o << "<tr><td>stiffness model</td><td>" << escape(est::to_string(e.stiffness->model)) << "</td>"
      << (with_truth ? "<td>" + escape(truth_model) + "</td>" : "") << "<td></td></tr>\n";
    if (e.stiffness->model != est::StiffnessModel::kRigid) {
      row("stiffness k", value_text(e.stiffness->k, e.stiffness->std),
          truth_sub(t, "stiffness", "k"), "N/m^n");
      row("stiffness n", value_text(e.stiffness->n, e.stiffness->n_std),
          truth_sub(t, "stiffness", "n"), "");
    }
    row("contact width", value_text(e.stiffness->contact_width, std::nullopt, 1e3), std::nullopt,
        "mm");
  } else {
    row("stiffness", "—", std::nullopt, "");
  }
  if (e.friction) {
    row("μ_s", value_text(e.friction->mu_s, e.friction->mu_s_std), truth_number(t, "mu_s"), "");
    row("μ_k", value_text(e.friction->mu_k, e.friction->mu_k_std), truth_number(t, "mu_k"), "");
    row("σ", value_text(e.friction->sigma, e.friction->sigma_std), truth_number(t, "sigma"),
        "N·s/m");
  } else {
    row("friction", "—", std::nullopt, "");
  }
  o << "</table>\n";
  page.para(source_note);
  if (!with_truth) {
    page.para("No truth file: the estimates stand alone.");
  }
}

// --- wrenches ---------------------------------------------------------------------------------

void wrench_section(Page& page, const ReportInput& in, const est::TraceEstimation* d) {
  page.section("wrenches", "Fingertip wrenches");
  if (in.trace == nullptr || d == nullptr || in.trace->samples.empty()) {
    page.figure(svg::empty_panel("fingertip wrenches", "no data: the trace has no samples", kFull,
                                 kEmptyHeight));
    return;
  }
  page.para(
      "Each finger's wrench in its sensor frame, tared (the free-air offsets and the Fz crosstalk "
      "that the estimation removed); the phases shaded.");
  const auto bands = phase_bands(*in.trace);
  std::vector<double> t;
  t.reserve(in.trace->samples.size());
  for (const auto& s : in.trace->samples) {
    t.push_back(s.t);
  }
  page.grid_open();
  for (int part = 0; part < 2; ++part) {  // forces, then moments
    for (int finger = 1; finger <= 2; ++finger) {
      svg::Plot plot("finger " + std::to_string(finger) + (part == 0 ? " forces" : " moments"),
                     "t [s]", part == 0 ? "F [N]" : "M [N·mm]");
      for (const auto& b : bands) {
        plot.add(b);
      }
      for (int axis = 0; axis < 3; ++axis) {
        const int k = part * 3 + axis;
        const double scale = part == 0 ? 1.0 : 1e3;
        std::vector<double> y;
        y.reserve(t.size());
        for (const auto& s : in.trace->samples) {
          const est::Wrench w = d->correction.apply(finger == 1 ? s.f1 : s.f2, finger);
          y.push_back(w(k) * scale);
        }
        svg::Series series{.name = std::string(part == 0 ? "F" : "M") + "xyz"[axis],
                           .colour = kColours[axis]};
        decimate(t, y, series.x, series.y);
        plot.add(std::move(series));
      }
      page.figure(plot.render(kHalf, kHeight));
    }
  }
  page.grid_close();
}

// --- squeeze ----------------------------------------------------------------------------------

// Force against closing from contact, the model's closing at each force, and the residuals:
// the pad alone (pad_compression) and the pad plus the object (object_compression).
void closing_plots(Page& page, const std::string& what, const std::vector<est::StepMean>& steps,
                   std::optional<double> contact, const est::PadEstimate& pad,
                   const std::optional<est::StiffnessEstimate>& object, double min_force) {
  svg::Plot fit(what + ": force against closing", "closing from contact [mm]", "grip force [N]");
  svg::Plot res(what + ": residuals of the fit", "grip force [N]", "closing − model [µm]");
  if (!contact || steps.empty()) {
    fit.set_empty_text(!contact ? "no data: no contact width" : "no data: no settled steps");
    res.set_empty_text("no data");
    page.figure(fit.render(kHalf, kHeight));
    page.figure(res.render(kHalf, kHeight));
    return;
  }
  svg::Series used{.name = "steps (fitted)", .colour = kColours[0], .mark = svg::Mark::kDots};
  svg::Series left{.name = "steps below contact", .colour = "#aaaaaa", .mark = svg::Mark::kDots};
  svg::Series residual{.name = "residual", .colour = kColours[3], .mark = svg::Mark::kDots};
  double f_max = 0.0;
  const auto model_closing = [&](double f) {
    double c = est::pad_compression(pad, f);
    if (object) {
      c += est::object_compression(*object, f).value_or(0.0);  // rigid: no compression
    }
    return c;
  };
  for (const auto& s : steps) {
    const double closing = *contact - s.width;
    auto& series = s.force > min_force ? used : left;
    series.x.push_back(closing * 1e3);
    series.y.push_back(s.force);
    if (s.force > min_force) {
      f_max = std::max(f_max, s.force);
      residual.x.push_back(s.force);
      residual.y.push_back((closing - model_closing(s.force)) * 1e6);
    }
  }
  svg::Series pad_curve{.name = "pad model", .colour = kColours[1], .dashed = true};
  svg::Series total{.name = object ? "pad + object model" : "", .colour = kColours[2]};
  constexpr int kCurvePoints = 80;
  for (int i = 0; i <= kCurvePoints && f_max > 0.0; ++i) {
    const double f = f_max * 1.05 * i / kCurvePoints;
    pad_curve.x.push_back(est::pad_compression(pad, f) * 1e3);
    pad_curve.y.push_back(f);
    total.x.push_back(model_closing(f) * 1e3);
    total.y.push_back(f);
  }
  fit.add(std::move(pad_curve));
  if (object) {
    fit.add(std::move(total));
  }
  fit.add(std::move(used));
  fit.add(std::move(left));
  res.add(svg::HLine{.y = 0.0, .label = "0", .colour = "#888888"});
  res.add(std::move(residual));
  res.set_empty_text("no data: no step in contact");
  page.figure(fit.render(kHalf, kHeight));
  page.figure(res.render(kHalf, kHeight));
}

void squeeze_section(Page& page, const ReportInput& in, const est::TraceEstimation* d) {
  page.section("squeeze", "Squeeze: force against closing");
  if (d == nullptr) {
    page.figure(svg::empty_panel("squeeze", "no data: no trace", kFull, kEmptyHeight));
    return;
  }
  const est::Estimate& e = d->estimate;
  const double min_force = in.options.stiffness.min_force;
  if (!d->pad_steps.empty()) {
    page.para("pad_calibration: the pad model f = k·Δⁿ fitted on the rigid block.");
    page.grid_open();
    if (d->pad_fit) {
      closing_plots(page, "pad calibration", d->pad_steps, d->pad_fit->contact_width,
                    d->pad_fit->pad, std::nullopt, in.options.pad.min_force);
    } else {
      page.figure(
          svg::empty_panel("pad calibration", "no data: the pad fit failed", kHalf, kHeight));
    }
    page.grid_close();
  }
  if (d->squeeze_steps.empty() || !e.pad) {
    std::string why = "no data: no pad model";
    if (d->squeeze_steps.empty()) {
      why = d->pad_steps.empty() ? "no data: no squeeze steps"
                                 : "no squeeze phase: the pad calibration's block is rigid by "
                                   "definition (physics.md §3.2)";
    }
    page.figure(svg::empty_panel("squeeze", why, kFull, kEmptyHeight));
    return;
  }
  page.para(
      "The squeeze's settled steps; the closing is measured from the fitted contact width. The "
      "pad model alone, and the pad plus the fitted object (physics.md §3.3).");
  const std::optional<double> contact =
      e.stiffness && e.stiffness->contact_width ? e.stiffness->contact_width : d->contact_width;
  page.grid_open();
  closing_plots(page, "squeeze", d->squeeze_steps, contact, *e.pad, e.stiffness, min_force);
  page.grid_close();
}

// --- slide ------------------------------------------------------------------------------------

void slide_section(Page& page, const ReportInput& in, const est::TraceEstimation* d) {
  page.section("slide", "Slide: F_t/F_n");
  if (d == nullptr || d->slide.empty()) {
    page.figure(svg::empty_panel("slide", "no data: no slide phase", kFull, kEmptyHeight));
    return;
  }
  const double min_normal = in.options.friction.min_normal_force;
  svg::Plot ratio("F_t / F_n through the slide", "t [s]", "F_t / F_n");
  svg::Plot forces("tangential and normal force", "t [s]", "F [N]");
  std::vector<double> t;
  std::vector<double> r;
  std::vector<double> ft;
  std::vector<double> fn;
  // Each step's motion shaded up to its stop; the plateau after it is where μ_k is read.
  std::map<int, std::pair<double, double>> moving;
  for (const auto& s : d->slide) {
    t.push_back(s.t);
    ft.push_back(s.tangential.norm());
    fn.push_back(s.normal);
    r.push_back(s.normal > min_normal ? s.tangential.norm() / s.normal : std::nan(""));
    if (!s.after_stop) {
      const auto it = moving.try_emplace(s.step, s.t, s.t).first;
      it->second.second = s.t;
    }
  }
  std::size_t colour = 0;
  for (const auto& [step, span] : moving) {
    const svg::Band band{span.first, span.second, "step " + std::to_string(step) + " to its stop",
                         kBandColours[colour++ % std::size(kBandColours)]};
    ratio.add(band);
    forces.add(band);
  }
  svg::Series rs{.name = "F_t/F_n", .colour = kColours[0]};
  decimate(t, r, rs.x, rs.y);
  ratio.add(std::move(rs));
  ratio.set_empty_text("no data: the normal force never reached " + general(min_normal) + " N");
  const auto& f = d->estimate.friction;
  if (f && f->mu_s) {
    ratio.add(svg::HLine{.y = *f->mu_s, .label = "μ_s " + general(*f->mu_s, 3)});
  }
  if (f && f->mu_k) {
    ratio.add(
        svg::HLine{.y = *f->mu_k, .label = "μ_k " + general(*f->mu_k, 3), .colour = "#9467bd"});
  }
  svg::Series fts{.name = "F_t (both fingers)", .colour = kColours[1]};
  decimate(t, ft, fts.x, fts.y);
  svg::Series fns{.name = "F_n (both fingers)", .colour = kColours[2]};
  decimate(t, fn, fns.x, fns.y);
  forces.add(std::move(fts));
  forces.add(std::move(fns));
  if (!f) {
    page.para("No friction estimate (see the warnings): no μ lines.");
  }
  page.grid_open();
  page.figure(ratio.render(kHalf, kHeight));
  page.figure(forces.render(kHalf, kHeight));
  page.grid_close();
}

// --- rotate -----------------------------------------------------------------------------------

void rotate_section(Page& page, const ReportInput& in, const est::TraceEstimation* d) {
  page.section("rotate", "Rotate: gravity directions and the COM");
  if (d == nullptr || d->poses.empty()) {
    page.figure(svg::empty_panel("rotate", "no data: no rotate poses", kFull, kEmptyHeight));
    return;
  }
  page.para(
      "Gravity in the grasp frame at each settled pose (unit vectors, numbered), projected on the "
      "three planes of the grasp frame; the red diamond is the direction of the estimated COM" +
      std::string(truth_of(in).is_object() ? ", the green ring the truth's." : "."));
  if (d->mass_com) {
    const auto& m = *d->mass_com;
    std::string text = "COM estimate [mm]:";
    for (int i = 0; i < 3; ++i) {
      text += std::string(" ") + "xyz"[i] + " " + value_text(m.com(i), m.com_std(i), 1e3) +
              (m.observable[static_cast<std::size_t>(i)] ? "" : " (not observable)");
    }
    text += "; mass " + value_text(m.mass, m.mass_std) + " kg; condition number " +
            general(m.condition_number, 3);
    page.para(text);
  }
  // A COM within two spreads of the grasp origin has no direction to speak of (a centred ball).
  const bool com_direction =
      d->mass_com && d->mass_com->com.norm() > 2.0 * d->mass_com->com_std.norm();
  if (d->mass_com && !com_direction) {
    page.para("The COM estimate lies within two spreads of the grasp origin: no direction drawn.");
  }
  std::optional<Eigen::Vector3d> truth_com;
  if (auto x = truth_at(truth_of(in), "com", 0), y = truth_at(truth_of(in), "com", 1),
      z = truth_at(truth_of(in), "com", 2);
      x && y && z) {
    truth_com = Eigen::Vector3d(*x, *y, *z);
  }
  constexpr std::array<std::pair<int, int>, 3> kPlanes{{{0, 1}, {0, 2}, {2, 1}}};
  page.grid_open();
  for (const auto& plane : kPlanes) {
    // Plain ints, not structured bindings: the lambda below captures them.
    const int a = plane.first;
    const int b = plane.second;
    const std::string an(1, "xyz"[a]);
    const std::string bn(1, "xyz"[b]);
    std::string title = "gravity directions, ";
    title += an;
    title += "–";
    title += bn;
    title += " plane";
    svg::Plot plot(title, "g_" + an + " / |g|", "g_" + bn + " / |g|");
    plot.set_x_range({-1.15, 1.15});
    plot.set_y_range({-1.15, 1.15});
    svg::Series circle{.name = "", .colour = "#bbbbbb", .dashed = true};
    for (int i = 0; i <= 120; ++i) {
      const double phi = 2.0 * std::numbers::pi * i / 120;
      circle.x.push_back(std::cos(phi));
      circle.y.push_back(std::sin(phi));
    }
    plot.add(std::move(circle));
    svg::Series g{.name = "poses", .colour = kColours[0], .mark = svg::Mark::kDots};
    for (std::size_t i = 0; i < d->poses.size(); ++i) {
      const Eigen::Vector3d& v = d->poses[i].gravity;
      const double n = v.norm();
      if (!(n > 0.0)) {
        continue;
      }
      g.x.push_back(v(a) / n);
      g.y.push_back(v(b) / n);
      plot.add(svg::Note{v(a) / n, v(b) / n, std::to_string(i)});
    }
    plot.add(std::move(g));
    const auto direction = [&](const Eigen::Vector3d& r, const char* name, const char* colour,
                               svg::Mark mark) {
      const double n = r.norm();
      if (n > 0.0) {
        plot.add(svg::Series{
            .name = name, .x = {r(a) / n}, .y = {r(b) / n}, .colour = colour, .mark = mark});
      }
    };
    if (truth_com) {
      direction(*truth_com, "COM truth", "#2ca02c", svg::Mark::kRings);
    }
    if (com_direction) {
      direction(d->mass_com->com, "COM estimate", "#d62728", svg::Mark::kDiamonds);
    }
    page.figure(plot.render(380, 400));
  }
  page.grid_close();
}

// --- recognition ------------------------------------------------------------------------------

void recognition_section(Page& page, const ReportInput& in) {
  page.section("recognition", "Recognition");
  const json* r = member(run_of(in), "recognition");
  if (r == nullptr || !r->is_object()) {
    page.figure(svg::empty_panel("recognition probabilities",
                                 run_of(in).is_object()
                                     ? "no recognition result (palpad has no recognition.model)"
                                     : "no recognition result (a trace file is not recognised)",
                                 kFull, 120));
    return;
  }
  std::vector<svg::Bar> bars;
  if (const json* c = member(*r, "candidates"); c != nullptr && c->is_array()) {
    for (const auto& cand : *c) {
      bars.push_back({string_or(cand, "label", "?"), number_or(cand, "probability", std::nan(""))});
    }
  }
  const bool unknown = bool_or(*r, "unknown", false);
  std::string text = unknown ? "unknown object" : "recognised as " + string_or(*r, "label", "—");
  if (const json* os = member(*r, "open_set"); os != nullptr && os->is_object()) {
    text += "; nearest " + string_or(*os, "nearest", "—") + ", distance² " +
            general(number_or(*os, "distance2", std::nan("")), 3) + " (bound " +
            general(number_or(*os, "bound2", std::nan("")), 3) + ")";
  }
  page.para(text);
  page.figure(svg::bar_chart("recognition probabilities", bars, kFull));
}

}  // namespace

std::string build_report(const ReportInput& in) {
  std::optional<est::TraceEstimation> detailed;
  if (in.trace != nullptr) {
    detailed = est::estimate_trace_detailed(*in.trace, in.name, in.options);
  }
  const est::TraceEstimation* d = detailed ? &*detailed : nullptr;
  // The table shows palpad's stored result for a run; the plots are this estimation of its
  // exported trace (the same function palpad calls, with these options).
  est::Estimate shown = d != nullptr ? d->estimate : est::Estimate{};
  shown.trace = in.name;
  std::string note = "Estimated here from the trace (palpactl, method " +
                     std::string(est::to_string(in.options.method)) + ").";
  if (run_of(in).is_object()) {
    if (auto stored = est::estimate_from_json(run_of(in))) {
      shown = *stored;
      note =
          "The estimates are palpad's stored result; the plots re-estimate its exported trace "
          "with the same functions (method " +
          std::string(est::to_string(in.options.method)) +
          ", palpactl's options: a configuration with other estimation options can differ).";
    } else {
      note = "palpad's stored estimate could not be read (" + stored.error().message +
             "): the estimates are this re-estimation of its exported trace.";
    }
  }
  Page page;
  std::ostringstream& o = page.raw();
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
    << "<meta name=\"viewport\" content=\"width=device-width\">"
    << "<title>palpa report: " << escape(in.name) << "</title><style>" << kStyle
    << "</style></head>\n<body>\n<h1>palpa run report: " << escape(in.name) << "</h1>\n";
  if (in.trace == nullptr) {
    page.para("No trace: the plots have no data.");
  }
  header_section(page, in, shown);
  estimates_section(page, in, shown, note);
  wrench_section(page, in, d);
  squeeze_section(page, in, d);
  slide_section(page, in, d);
  rotate_section(page, in, d);
  recognition_section(page, in);
  page.close();
  o << "<p class=\"note\">Written by palpactl " << escape(PALPA_VERSION)
    << ". Self-contained: no script, nothing fetched.</p>\n</body></html>\n";
  return page.take();
}

}  // namespace palpactl
