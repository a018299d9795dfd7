// The palpa-vs-thesis table of docs/estimation.md: every trace with a truth file under the given
// folder (recursively), both methods, errors against the truth, as a Markdown table.
//   build/<dir>/tests/estimation/estimation_compare_table tests/data/traces
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "estimation/estimate_trace.hpp"
#include "estimation/stiffness.hpp"
#include "estimation/trace.hpp"

namespace {

using namespace palpa::estimation;
namespace fs = std::filesystem;

struct Row {
  std::optional<double> mass_pct;
  std::optional<double> com_mm;  // largest |error| over the observable components
  int not_observable = 0;
  std::optional<double> stiffness_pct;  // secant at 5 N; nullopt: rigid as it should be
  std::string stiffness_note;
  std::optional<double> mu_s, mu_k;
};

std::string fmt(const std::optional<double>& v, int digits, bool sign) {
  if (!v) {
    return "–";
  }
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << (sign ? std::showpos : std::noshowpos) << *v;
  return out.str();
}

Row row_of(const Estimate& e, const nlohmann::json& truth) {
  Row r;
  const double m = truth["mass"].get<double>();
  if (e.mass) {
    r.mass_pct = 100.0 * (e.mass->value - m) / m;
  }
  if (e.com) {
    double worst = 0.0;
    bool any = false;
    for (std::size_t i = 0; i < 3; ++i) {
      if (!e.com->value[i]) {
        ++r.not_observable;
        continue;
      }
      worst = std::max(worst, std::abs(*e.com->value[i] - truth["com"][i].get<double>()) * 1e3);
      any = true;
    }
    if (any) {
      r.com_mm = worst;
    }
  }
  const auto& ts = truth["stiffness"];
  if (e.stiffness) {
    if (ts["model"] == "rigid") {
      r.stiffness_note = e.stiffness->model == StiffnessModel::kRigid ? "rigid ✓" : "not rigid ✗";
    } else if (e.stiffness->model == StiffnessModel::kRigid) {
      r.stiffness_note = "rigid ✗";
    } else {
      const double f = 5.0;
      const double k = ts["k"].get<double>(), n = ts["n"].get<double>();
      const double expected = f / std::pow(f / k, 1.0 / n);
      if (const auto s = secant_stiffness(*e.stiffness, f)) {
        r.stiffness_pct = 100.0 * (*s - expected) / expected;
      }
      if (e.stiffness->model == StiffnessModel::kPower) {
        r.stiffness_note = " (power)";
      }
    }
  }
  if (e.friction) {
    if (e.friction->mu_s) {
      r.mu_s = *e.friction->mu_s - truth["mu_s"].get<double>();
    }
    if (e.friction->mu_k) {
      r.mu_k = *e.friction->mu_k - truth["mu_k"].get<double>();
    }
  }
  return r;
}

std::string com_cell(const Row& r) {
  std::string s = fmt(r.com_mm, 2, false);
  if (r.not_observable > 0) {
    s += " (" + std::to_string(r.not_observable) + " n/o)";
  }
  return s;
}

std::string stiffness_cell(const Row& r) {
  return r.stiffness_pct ? fmt(r.stiffness_pct, 2, true) + r.stiffness_note : r.stiffness_note;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s TRACE_FOLDER\n", argv[0]);
    return 2;
  }
  std::vector<fs::path> paths;
  for (const auto& entry : fs::recursive_directory_iterator(argv[1])) {
    fs::path truth = entry.path();
    truth.replace_extension(".truth.json");
    if (entry.path().extension() == ".jsonl" && fs::exists(truth)) {
      paths.push_back(entry.path());
    }
  }
  std::sort(paths.begin(), paths.end());
  std::fputs(
      "| trace | mass % palpa | thesis | COM mm palpa | thesis | stiffness % palpa | thesis "
      "| μ_s palpa | thesis | μ_k palpa |\n|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n",
      stdout);
  double sum[2][4] = {};  // |mass %|, |stiffness %|, |μ_s|, worst COM mm
  int count[2][4] = {};
  for (const auto& path : paths) {
    std::ifstream in(path);
    auto trace = read_trace(in);
    if (!trace) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), trace.error().message.c_str());
      return 1;
    }
    fs::path truth_path = path;
    truth_path.replace_extension(".truth.json");
    std::ifstream tin(truth_path);
    const auto truth = nlohmann::json::parse(tin);
    Row rows[2];
    for (int m = 0; m < 2; ++m) {
      EstimationOptions o;
      o.method = m == 0 ? Method::kPalpa : Method::kThesis;
      rows[m] = row_of(estimate_trace(*trace, path.string(), o), truth);
      const Row& r = rows[m];
      const std::optional<double> values[4] = {r.mass_pct, r.stiffness_pct, r.mu_s, r.com_mm};
      for (int k = 0; k < 4; ++k) {
        if (values[k]) {
          sum[m][k] += std::abs(*values[k]);
          ++count[m][k];
        }
      }
    }
    std::string name = fs::relative(path, argv[1]).string();
    name = name.substr(0, name.size() - 6);  // ".jsonl"
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", name.c_str(),
                fmt(rows[0].mass_pct, 2, true).c_str(), fmt(rows[1].mass_pct, 2, true).c_str(),
                com_cell(rows[0]).c_str(), com_cell(rows[1]).c_str(),
                stiffness_cell(rows[0]).c_str(), stiffness_cell(rows[1]).c_str(),
                fmt(rows[0].mu_s, 3, true).c_str(), fmt(rows[1].mu_s, 3, true).c_str(),
                fmt(rows[0].mu_k, 3, true).c_str());
  }
  auto mean = [&](int m, int k) {
    return count[m][k] > 0 ? std::optional<double>(sum[m][k] / count[m][k]) : std::nullopt;
  };
  std::printf(
      "| **mean \\|error\\|** | **%s** | **%s** | **%s** | **%s** | **%s** | **%s** | **%s** | "
      "**%s** | |\n",
      fmt(mean(0, 0), 2, false).c_str(), fmt(mean(1, 0), 2, false).c_str(),
      fmt(mean(0, 3), 2, false).c_str(), fmt(mean(1, 3), 2, false).c_str(),
      fmt(mean(0, 1), 2, false).c_str(), fmt(mean(1, 1), 2, false).c_str(),
      fmt(mean(0, 2), 3, false).c_str(), fmt(mean(1, 2), 3, false).c_str());
  return 0;
}
