#include "estimation/trace.hpp"

#include <Eigen/LU>  // Matrix3d::determinant(), used below; <Eigen/Core> only declares it
#include <nlohmann/json.hpp>

#include <cmath>
#include <istream>
#include <limits>
#include <ostream>
#include <streambuf>
#include <string>
#include <string_view>

namespace palpa::estimation {
namespace {

using nlohmann::json;

struct LineContext {
  std::size_t line;
  Unexpected<Error> error(std::string_view field, std::string_view reason) const {
    return fail("line " + std::to_string(line) + ": field " + std::string(field) + ": " +
                std::string(reason));
  }
};

// The field of `object`, or null when it is absent.
const json* member(const json& object, const char* name) {
  const auto it = object.find(name);
  return it == object.end() ? nullptr : &*it;
}

Result<double> number(const LineContext& ctx, const json& value, std::string_view field) {
  if (!value.is_number()) {
    return ctx.error(field, "not a number");
  }
  const double x = value.get<double>();
  if (!std::isfinite(x)) {
    return ctx.error(field, "not finite");
  }
  return x;
}

Result<double> required_number(const LineContext& ctx, const json& object, const char* name) {
  const json* value = member(object, name);
  if (value == nullptr) {
    return ctx.error(name, "missing");
  }
  return number(ctx, *value, name);
}

Result<std::optional<double>> optional_number(const LineContext& ctx, const json& object,
                                              const char* name) {
  const json* value = member(object, name);
  if (value == nullptr || value->is_null()) {
    return std::optional<double>{};
  }
  auto x = number(ctx, *value, name);
  if (!x) {
    return fail(x.error());
  }
  return std::optional<double>{*x};
}

Result<int> integer(const LineContext& ctx, const json& value, std::string_view field) {
  if (!value.is_number_integer()) {
    // 2.0 is accepted as 2: writers in other languages print integers as floats.
    if (value.is_number_float()) {
      const double x = value.get<double>();
      if (std::isfinite(x) && x == std::floor(x) && std::abs(x) < 1e9) {
        return static_cast<int>(x);
      }
    }
    return ctx.error(field, "not an integer");
  }
  const auto x = value.get<std::int64_t>();
  if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max()) {
    return ctx.error(field, "out of range");
  }
  return static_cast<int>(x);
}

template <int N>
Result<Eigen::Matrix<double, N, 1>> vector_of(const LineContext& ctx, const json& value,
                                              std::string_view field) {
  if (!value.is_array() || value.size() != static_cast<std::size_t>(N)) {
    return ctx.error(field, "not an array of " + std::to_string(N) + " numbers");
  }
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    auto x = number(ctx, value[static_cast<std::size_t>(i)],
                    std::string(field) + "[" + std::to_string(i) + "]");
    if (!x) {
      return fail(x.error());
    }
    out(i) = *x;
  }
  return out;
}

// 9 numbers, row-major, that form a rotation (orthonormal, det +1, within rounding of the writer).
Result<Eigen::Matrix3d> rotation_of(const LineContext& ctx, const json& value,
                                    std::string_view field) {
  auto flat = vector_of<9>(ctx, value, field);
  if (!flat) {
    return fail(flat.error());
  }
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      r(i, j) = (*flat)(3 * i + j);
    }
  }
  const double orthogonality =
      (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > 1e-3 || r.determinant() < 0.0) {
    return ctx.error(field, "not a rotation matrix");
  }
  return r;
}

Result<Phase> phase_of(const LineContext& ctx, const json& value) {
  if (!value.is_string()) {
    return ctx.error("phase", "not a string");
  }
  const auto& s = value.get_ref<const std::string&>();
  if (const auto phase = phase_from_name(s)) {
    return *phase;
  }
  return ctx.error("phase", "unknown phase \"" + s + "\"");
}

Result<std::optional<std::string>> optional_string(const LineContext& ctx, const json& object,
                                                   const char* name) {
  const json* value = member(object, name);
  if (value == nullptr || value->is_null()) {
    return std::optional<std::string>{};
  }
  if (!value->is_string()) {
    return ctx.error(name, "not a string");
  }
  return std::optional<std::string>{value->get<std::string>()};
}

Result<TraceHeader> parse_header(const LineContext& ctx, const json& j) {
  TraceHeader h;
  const json* format = member(j, "format");
  if (format == nullptr) {
    return ctx.error("format", "missing");
  }
  if (!format->is_string() || format->get<std::string>() != "palpa-trace") {
    return ctx.error("format", "not \"palpa-trace\"");
  }
  const json* version = member(j, "version");
  if (version == nullptr) {
    return ctx.error("version", "missing");
  }
  auto v = integer(ctx, *version, "version");
  if (!v) {
    return fail(v.error());
  }
  if (*v != 1) {
    return ctx.error("version", "unsupported version " + std::to_string(*v));
  }
  h.version = *v;
  auto d = required_number(ctx, j, "d_offset");
  if (!d) {
    return fail(d.error());
  }
  h.d_offset = *d;
  for (auto [name, target] : {std::pair{"label", &h.label}, std::pair{"created", &h.created},
                              std::pair{"source", &h.source}}) {
    auto s = optional_string(ctx, j, name);
    if (!s) {
      return fail(s.error());
    }
    *target = *s;
  }
  if (const json* tool = member(j, "tool"); tool != nullptr && !tool->is_null()) {
    if (!tool->is_object()) {
      return ctx.error("tool", "not an object");
    }
    if (const json* r = member(*tool, "R_f_g"); r != nullptr) {
      auto rot = rotation_of(ctx, *r, "tool.R_f_g");
      if (!rot) {
        return fail(rot.error());
      }
      h.rotation_flange_grasp = *rot;
    }
  }
  if (const json* pad = member(j, "pad"); pad != nullptr && !pad->is_null()) {
    if (!pad->is_object()) {
      return ctx.error("pad", "not an object");
    }
    PadEstimate p;
    const json* model = member(*pad, "model");
    if (model == nullptr || !model->is_string()) {
      return ctx.error("pad.model", "missing or not a string");
    }
    p.model = model->get<std::string>();
    if (p.model != "quadratic" && p.model != "power") {
      return ctx.error("pad.model", "neither \"quadratic\" nor \"power\"");
    }
    const json* k = member(*pad, "k");
    if (k == nullptr) {
      return ctx.error("pad.k", "missing");
    }
    auto kv = number(ctx, *k, "pad.k");
    if (!kv) {
      return fail(kv.error());
    }
    if (*kv <= 0.0) {
      return ctx.error("pad.k", "not positive");
    }
    p.k = *kv;
    p.n = 2.0;
    if (const json* n = member(*pad, "n"); n != nullptr && !n->is_null()) {
      auto nv = number(ctx, *n, "pad.n");
      if (!nv) {
        return fail(nv.error());
      }
      if (*nv <= 0.0) {
        return ctx.error("pad.n", "not positive");
      }
      p.n = *nv;
    } else if (p.model == "power") {
      return ctx.error("pad.n", "missing for a power model");
    }
    if (p.model == "quadratic" && p.n != 2.0) {
      return ctx.error("pad.n", "a quadratic model has n = 2");
    }
    if (const json* sd = member(*pad, "std"); sd != nullptr && !sd->is_null()) {
      auto sv = number(ctx, *sd, "pad.std");
      if (!sv) {
        return fail(sv.error());
      }
      if (*sv < 0.0) {
        return ctx.error("pad.std", "negative");
      }
      p.std = *sv;
    }
    h.pad = p;
  }
  return h;
}

Result<EventKind> event_kind_of(const LineContext& ctx, const json& value) {
  if (!value.is_string()) {
    return ctx.error("event", "not a string");
  }
  const auto& s = value.get_ref<const std::string&>();
  if (s == "phase_start") {
    return EventKind::kPhaseStart;
  }
  if (s == "phase_end") {
    return EventKind::kPhaseEnd;
  }
  if (s == "settled") {
    return EventKind::kSettled;
  }
  if (s == "contact") {
    return EventKind::kContact;
  }
  if (s == "stop") {
    return EventKind::kStop;
  }
  if (s == "abort") {
    return EventKind::kAbort;
  }
  return ctx.error("event", "unknown event \"" + s + "\"");
}

Result<Event> parse_event(const LineContext& ctx, const json& j, double t) {
  Event e;
  e.t = t;
  auto kind = event_kind_of(ctx, j.at("event"));
  if (!kind) {
    return fail(kind.error());
  }
  e.kind = *kind;
  if (const json* p = member(j, "phase"); p != nullptr && !p->is_null()) {
    auto phase = phase_of(ctx, *p);
    if (!phase) {
      return fail(phase.error());
    }
    e.phase = *phase;
  }
  if (const json* s = member(j, "step"); s != nullptr && !s->is_null()) {
    auto step = integer(ctx, *s, "step");
    if (!step) {
      return fail(step.error());
    }
    e.step = *step;
  }
  auto width = optional_number(ctx, j, "width");
  if (!width) {
    return fail(width.error());
  }
  e.width = *width;
  auto reason = optional_string(ctx, j, "reason");
  if (!reason) {
    return fail(reason.error());
  }
  e.reason = *reason;
  return e;
}

Result<Sample> parse_sample(const LineContext& ctx, const json& j, double t) {
  Sample s;
  s.t = t;
  const json* phase = member(j, "phase");
  if (phase == nullptr) {
    return ctx.error("phase", "missing");
  }
  auto p = phase_of(ctx, *phase);
  if (!p) {
    return fail(p.error());
  }
  s.phase = *p;
  const json* step = member(j, "step");
  if (step == nullptr) {
    return ctx.error("step", "missing");
  }
  auto st = integer(ctx, *step, "step");
  if (!st) {
    return fail(st.error());
  }
  if (*st < 0) {
    return ctx.error("step", "negative");
  }
  s.step = *st;
  auto width = required_number(ctx, j, "width");
  if (!width) {
    return fail(width.error());
  }
  if (*width < 0.0) {
    return ctx.error("width", "negative");
  }
  s.width = *width;
  auto grip = optional_number(ctx, j, "grip");
  if (!grip) {
    return fail(grip.error());
  }
  s.grip = *grip;
  for (auto [name, target] : {std::pair{"f1", &s.f1}, std::pair{"f2", &s.f2}}) {
    const json* f = member(j, name);
    if (f == nullptr) {
      return ctx.error(name, "missing");
    }
    auto w = vector_of<6>(ctx, *f, name);
    if (!w) {
      return fail(w.error());
    }
    *target = *w;
  }
  if (const json* r = member(j, "R"); r != nullptr && !r->is_null()) {
    auto rot = rotation_of(ctx, *r, "R");
    if (!rot) {
      return fail(rot.error());
    }
    s.rotation = *rot;
  }
  if (const json* q = member(j, "q"); q != nullptr && !q->is_null()) {
    auto qv = vector_of<7>(ctx, *q, "q");
    if (!qv) {
      return fail(qv.error());
    }
    s.q = *qv;
  }
  if (const json* v = member(j, "v"); v != nullptr && !v->is_null()) {
    auto vv = vector_of<3>(ctx, *v, "v");
    if (!vv) {
      return fail(vv.error());
    }
    s.v = *vv;
  }
  if (s.phase == Phase::kSlide && !s.v) {
    return ctx.error("v", "missing (required in slide)");
  }
  return s;
}

json rotation_json(const Eigen::Matrix3d& r) {
  json a = json::array();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      a.push_back(r(i, j));
    }
  }
  return a;
}

template <class V>
json vector_json(const V& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    a.push_back(v(i));
  }
  return a;
}

bool all_finite(const Sample& s) {
  bool ok = std::isfinite(s.t) && std::isfinite(s.width) && s.f1.allFinite() && s.f2.allFinite();
  ok = ok && (!s.grip || std::isfinite(*s.grip)) && (!s.rotation || s.rotation->allFinite());
  ok = ok && (!s.q || s.q->allFinite()) && (!s.v || s.v->allFinite());
  return ok;
}

}  // namespace

const char* to_string(EventKind kind) {
  switch (kind) {
    case EventKind::kPhaseStart:
      return "phase_start";
    case EventKind::kPhaseEnd:
      return "phase_end";
    case EventKind::kSettled:
      return "settled";
    case EventKind::kContact:
      return "contact";
    case EventKind::kStop:
      return "stop";
    case EventKind::kAbort:
      return "abort";
  }
  return "abort";
}

namespace {

// Reads one line into `text` (without its '\n'), the last one also without a final '\n', like
// std::getline; but never keeps more than `max` bytes: a longer line is kTooLong.
enum class LineRead { kLine, kEnd, kTooLong };
LineRead read_bounded_line(std::istream& in, std::string& text, std::size_t max) {
  text.clear();
  std::istream::sentry sentry(in, /*noskipws=*/true);
  if (!sentry) {
    return LineRead::kEnd;
  }
  std::streambuf* buf = in.rdbuf();
  bool any = false;
  while (true) {
    const int c = buf->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      return any ? LineRead::kLine : LineRead::kEnd;
    }
    any = true;
    if (c == '\n') {
      return LineRead::kLine;
    }
    if (text.size() == max) {
      return LineRead::kTooLong;
    }
    text.push_back(static_cast<char>(c));
  }
}

}  // namespace

Result<Trace> read_trace(std::istream& in) {
  Trace trace;
  std::string text;
  std::size_t line_no = 0;
  bool have_header = false;
  double last_t = -std::numeric_limits<double>::infinity();
  while (true) {
    const LineRead got = read_bounded_line(in, text, kMaxTraceLineBytes);
    if (got == LineRead::kEnd) {
      break;
    }
    ++line_no;
    if (got == LineRead::kTooLong) {
      return fail("line " + std::to_string(line_no) + ": longer than " +
                  std::to_string(kMaxTraceLineBytes) + " bytes (the bound of one trace line)");
    }
    const LineContext ctx{line_no};
    if (text.find_first_not_of(" \t\r") == std::string::npos) {
      continue;
    }
    json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) {
      return fail("line " + std::to_string(line_no) + ": not valid JSON");
    }
    if (!j.is_object()) {
      return fail("line " + std::to_string(line_no) + ": not a JSON object");
    }
    if (!have_header) {
      auto header = parse_header(ctx, j);
      if (!header) {
        return fail(header.error());
      }
      trace.header = std::move(*header);
      have_header = true;
      continue;
    }
    auto t = required_number(ctx, j, "t");
    if (!t) {
      return fail(t.error());
    }
    if (*t < last_t) {
      return ctx.error("t", "decreases (previous " + std::to_string(last_t) + ")");
    }
    last_t = *t;
    if (member(j, "event") != nullptr) {
      auto e = parse_event(ctx, j, *t);
      if (!e) {
        return fail(e.error());
      }
      e->sample_index = trace.samples.size();
      trace.events.push_back(std::move(*e));
    } else {
      auto s = parse_sample(ctx, j, *t);
      if (!s) {
        return fail(s.error());
      }
      trace.samples.push_back(std::move(*s));
    }
  }
  if (in.bad()) {
    return fail("read error after line " + std::to_string(line_no));
  }
  if (!have_header) {
    return fail("line 1: field format: missing (empty trace)");
  }
  return trace;
}

// Numbers are nlohmann::json's: text that reads back to the same double, bit for bit (trace_test),
// and nearly the shortest such (its Grisu2 is one character longer than std::to_chars' for 44 of
// the 101 134 numbers of a recorded trace). A recorded trace is large because its noise has 17
// digits.
Status write_trace(std::ostream& out, const Trace& trace) {
  const TraceHeader& h = trace.header;
  json header = {{"format", "palpa-trace"}, {"version", 1}, {"d_offset", h.d_offset}};
  if (!std::isfinite(h.d_offset)) {
    return fail("header: field d_offset: not finite");
  }
  if (h.label) {
    header["label"] = *h.label;
  }
  if (h.created) {
    header["created"] = *h.created;
  }
  if (h.source) {
    header["source"] = *h.source;
  }
  if (h.rotation_flange_grasp) {
    header["tool"] = {{"R_f_g", rotation_json(*h.rotation_flange_grasp)}};
  }
  if (h.pad) {
    header["pad"] = {{"model", h.pad->model}, {"k", h.pad->k}, {"n", h.pad->n}};
    if (h.pad->std) {
      // The pad's std (a stored calibration's, or the configured pad's uncertainty): without it an
      // exported run re-estimates its stiffness spread without the pad's share.
      header["pad"]["std"] = *h.pad->std;
    }
  }
  out << header.dump() << '\n';

  std::size_t next_event = 0;
  auto write_events_before = [&](std::size_t sample_index) {
    while (next_event < trace.events.size() &&
           trace.events[next_event].sample_index <= sample_index) {
      const Event& e = trace.events[next_event++];
      json j = {{"t", e.t}, {"event", to_string(e.kind)}};
      if (e.phase) {
        j["phase"] = to_string(*e.phase);
      }
      if (e.step) {
        j["step"] = *e.step;
      }
      if (e.width) {
        j["width"] = *e.width;
      }
      if (e.reason) {
        j["reason"] = *e.reason;
      }
      out << j.dump() << '\n';
    }
  };
  for (std::size_t i = 0; i < trace.samples.size(); ++i) {
    write_events_before(i);
    const Sample& s = trace.samples[i];
    if (!all_finite(s)) {
      return fail("sample " + std::to_string(i) + ": not finite");
    }
    json j = {{"t", s.t}, {"phase", to_string(s.phase)}, {"step", s.step}};
    if (s.rotation) {
      j["R"] = rotation_json(*s.rotation);
    }
    if (s.q) {
      j["q"] = vector_json(*s.q);
    }
    j["width"] = s.width;
    if (s.grip) {
      j["grip"] = *s.grip;
    }
    j["f1"] = vector_json(s.f1);
    j["f2"] = vector_json(s.f2);
    if (s.v) {
      j["v"] = vector_json(*s.v);
    }
    out << j.dump() << '\n';
  }
  write_events_before(std::numeric_limits<std::size_t>::max());
  if (!out) {
    return fail("write error");
  }
  return {};
}

}  // namespace palpa::estimation
