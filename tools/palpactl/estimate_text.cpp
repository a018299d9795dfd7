#include "tools/palpactl/estimate_text.hpp"

#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include "estimation/stiffness.hpp"
#include "tools/palpactl/spread_precision.hpp"

namespace palpactl {
namespace {

using namespace palpa::estimation;

// format is "%.Nf" or "%.Ng" (printf's meaning, without printf's unchecked format strings).
std::string fmt(const char* format, double value) {
  const std::string f(format);
  const int digits = f[2] - '0';
  std::ostringstream out;
  if (f.back() == 'f') {
    out << std::fixed;
  }
  out << std::setprecision(digits) << value;
  return out.str();
}

// The value at the precision its spread justifies (spread_precision.hpp); `format` where the
// spread is missing or says nothing of the precision (0, not finite).
std::string value_std(const std::optional<double>& v, const std::optional<double>& s,
                      const char* format, double scale = 1.0) {
  if (!v) {
    return "—";
  }
  if (s) {
    if (auto text = with_spread(*v * scale, *s * scale)) {
      return *text;
    }
    return fmt(format, *v * scale) + " ± " + fmt(format, *s * scale);
  }
  return fmt(format, *v * scale);
}

}  // namespace

// A short table a person reads at a glance.
void print_estimate(std::ostream& out, const Estimate& e) {
  out << e.trace << (e.label ? "  (" + *e.label + ")" : std::string()) << "  [method "
      << to_string(e.method) << "]\n";
  auto row = [&](const char* name, const std::string& value) {
    out << "  " << name;
    for (std::size_t i = std::string(name).size(); i < 12; ++i) {
      out << ' ';
    }
    out << value << '\n';
  };
  row("mass", e.mass ? value_std(e.mass->value, e.mass->std, "%.4f") + " kg" : "—");
  if (e.com) {
    std::string com;
    for (std::size_t i = 0; i < 3; ++i) {
      com += std::string(i ? ",  " : "") + "xyz"[i] + " " +
             (e.com->value[i] ? value_std(e.com->value[i], e.com->std[i], "%.2f", 1e3)
                              : "not observable (± " + spread_text(e.com->std[i] * 1e3) + ")");
    }
    row("com [mm]", com);
  } else {
    row("com [mm]", "—");
  }
  row("cond", e.condition_number ? fmt("%.1f", *e.condition_number) : "—");
  if (e.pad) {
    row("pad", e.pad->model + " k " + value_std(e.pad->k, e.pad->std, "%.4g") + " N/m^" +
                   fmt("%.2f", e.pad->n));
  } else {
    row("pad", "—");
  }
  if (!e.stiffness) {
    row("stiffness", "—");
  } else if (e.stiffness->model == StiffnessModel::kRigid) {
    row("stiffness", "rigid");
  } else {
    std::string s = std::string(to_string(e.stiffness->model)) + " k " +
                    value_std(e.stiffness->k, e.stiffness->std, "%.5g");
    if (e.stiffness->model == StiffnessModel::kPower) {
      s += " N/m^" + fmt("%.3f", e.stiffness->n.value_or(1.0));
      if (auto secant = secant_stiffness(*e.stiffness, 5.0)) {
        s += "  (secant at 5 N: " + fmt("%.0f", *secant) + " N/m)";
      }
    } else {
      s += " N/m";
    }
    row("stiffness", s);
  }
  if (e.friction) {
    row("mu_s", value_std(e.friction->mu_s, e.friction->mu_s_std, "%.3f"));
    row("mu_k", value_std(e.friction->mu_k, e.friction->mu_k_std, "%.3f"));
    row("sigma", e.friction->sigma
                     ? value_std(e.friction->sigma, e.friction->sigma_std, "%.2f") + " N·s/m"
                     : "—");
  } else {
    row("friction", "—");
  }
  for (const auto& w : e.warnings) {
    out << "  warning: " << w << '\n';
  }
}

}  // namespace palpactl
