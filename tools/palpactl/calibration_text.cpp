// How palpactl shows a pad calibration (calibration_text.hpp).
#include "tools/palpactl/calibration_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tools/palpactl/json_field.hpp"

namespace palpactl {
namespace {

using nlohmann::json;

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

std::string age_text(double seconds) {
  const auto s = static_cast<long long>(std::max(0.0, seconds));
  if (s >= 86400) {
    return std::to_string(s / 86400) + "d " + std::to_string(s % 86400 / 3600) + "h";
  }
  if (s >= 3600) {
    return std::to_string(s / 3600) + "h " + std::to_string(s % 3600 / 60) + "m";
  }
  if (s >= 60) {
    return std::to_string(s / 60) + "m " + std::to_string(s % 60) + "s";
  }
  return std::to_string(s) + "s";
}

std::string pad_calibration_line(const json& section) {
  if (!section.is_object()) {
    return "pad calibration: unknown (palpad did not say)";
  }
  const json in_use = section.value("in_use", json());
  if (!in_use.is_object()) {
    const json configured = section.value("configured", json::object());
    const json k = configured.is_object() ? configured.value("k", json()) : json();
    if (!k.is_number()) {
      return "pad calibration: none, and no explorer.pad_k: stiffness needs one (palpactl "
             "calibrate pads)";
    }
    return "pad calibration: none: the configured explorer.pad_k " + number_text(k.get<double>()) +
           " ± " + number_text(100.0 * number_or(configured, "rel_std", 0.0)) +
           " % (palpactl calibrate pads)";
  }
  std::string out = "pad calibration " + in_use.value("id", json()).dump();
  if (const json run = in_use.value("run_id", json()); run.is_number()) {
    out += " from run " + run.dump();
  }
  if (const json date = in_use.value("date", json()); date.is_string()) {
    out += ", " + date.get<std::string>();
  }
  if (const json age = in_use.value("age_s", json()); age.is_number()) {
    out += " (" + age_text(age.get<double>()) + " ago)";
  }
  const json pad = in_use.value("pad", json());
  if (pad.is_object() && pad.value("k", json()).is_number()) {
    const double k = pad["k"].get<double>();
    out += ": " + string_or(pad, "model", "?") + " k " + number_text(k);
    if (const json std = pad.value("std", json()); std.is_number() && k > 0.0) {
      out += " ± " + number_text(100.0 * std.get<double>() / k) + " %";
    }
    if (const json n = pad.value("n", json()); n.is_number()) {
      out += ", n " + number_text(n.get<double>());
    }
  }
  return out;
}

}  // namespace palpactl
