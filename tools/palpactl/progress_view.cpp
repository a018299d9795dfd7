#include "tools/palpactl/progress_view.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>

#include "tools/palpactl/json_field.hpp"
#include "tools/palpactl/spread_precision.hpp"

namespace palpactl {

namespace {

// The estimates the run has so far (palpad estimates at each phase's end), as "  mass 0.281 ±
// 0.004 kg": mass, stiffness and kinetic friction, those that exist, at their spread's precision.
std::string running_estimate(const nlohmann::json& params) {
  const auto it = params.find("estimate");
  if (it == params.end() || !it->is_object()) {
    return {};
  }
  std::string out;
  const auto add = [&out](const char* name, const nlohmann::json& value, const nlohmann::json& std,
                          const char* unit) {
    if (!value.is_number() || !std.is_number()) {
      return;
    }
    if (auto text = with_spread(value.get<double>(), std.get<double>())) {
      out += std::string("  ") + name + " " + *text + unit;
    }
  };
  const nlohmann::json& e = *it;
  if (const auto m = e.find("mass"); m != e.end() && m->is_object()) {
    add("mass", m->value("value", nlohmann::json()), m->value("std", nlohmann::json()), " kg");
  }
  if (const auto k = e.find("stiffness"); k != e.end() && k->is_object()) {
    add("k", k->value("k", nlohmann::json()), k->value("std", nlohmann::json()), "");
  }
  if (const auto f = e.find("friction"); f != e.end() && f->is_object()) {
    const nlohmann::json std = f->value("std", nlohmann::json());
    add("\u03bc_k", f->value("mu_k", nlohmann::json()),
        std.is_array() && std.size() > 1 ? std[1] : nlohmann::json(), "");
  }
  return out;
}

}  // namespace

void ProgressView::show(const std::string& method, const nlohmann::json& params,
                        Clock::time_point now) {
  if (!params.is_object()) {
    return;
  }
  if (method == "phase") {
    end_line();
    const std::string event = string_or(params, "event");
    const std::string phase = string_or(params, "phase");
    out_ << "  " << event << " " << phase;
    if (const std::string reason = string_or(params, "reason"); !reason.empty()) {
      out_ << ": " << reason;
    }
    out_ << "\n" << std::flush;
    if (event == "phase_start") {
      phase_ = phase;
      start_ = now;
      last_.clear();
    } else if ((event == "phase_end" || event == "abort" || event == "stop") && phase == phase_) {
      phase_.clear();  // the phase is over: a snapshot of it now is stale
    }
    return;
  }
  if (method == "waiting") {
    // palpad waits for the cell before the run (one notification each time what it waits for
    // changes): one line each, as the phase events.
    end_line();
    out_ << "  waiting: " << string_or(params, "for") << "\u2026\n" << std::flush;
    return;
  }
  if (method != "progress" || phase_.empty() || string_or(params, "phase") != phase_) {
    return;  // a snapshot of another phase, or of none: stale by the time it came
  }
  const double fraction = number_or(params, "fraction", 0.0);
  std::ostringstream line;
  std::array<char, 16> percent{};
  std::snprintf(percent.data(), percent.size(), "[%3ld%%]", std::lround(fraction * 100.0));
  line << percent.data() << " " << phase_;
  if (const long long steps = integer_or(params, "steps", 0); steps > 0) {
    // The hold running now, counted from 1, of the phase's (protocols aside: interfaces.md).
    line << " step " << std::min(integer_or(params, "step", 0) + 1, steps) << "/" << steps;
  }
  line << running_estimate(params);
  const std::string text = line.str();
  if (tty_) {
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    std::array<char, 32> seconds{};
    std::snprintf(seconds.data(), seconds.size(), "  %.1f s", elapsed);
    // \r and a clear to the end of the line: the new text may be shorter than the old.
    out_ << "\r" << text << seconds.data() << "\x1b[K" << std::flush;
    open_ = true;
  } else if (text != last_) {
    out_ << text << "\n" << std::flush;
  }
  last_ = text;
}

void ProgressView::end_line() {
  if (open_) {
    out_ << "\n";
    open_ = false;
  }
}

}  // namespace palpactl
