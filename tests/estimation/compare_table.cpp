// The palpa-vs-thesis table of docs/estimation.md: every trace with a truth file under the given
// folders (recursively), errors against the truth, as a Markdown table. palpa runs on every trace;
// the thesis method only on the traces whose rotate poses are the thesis's (pose_set.hpp): on
// others it is not the thesis's baseline, and its cells are "—" (the table's footnote says so).
//   build/<dir>/tests/estimation/estimation_compare_table tests/data/traces [MORE_FOLDERS...]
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
#include <utility>
#include <vector>

#include "estimation/estimate_trace.hpp"
#include "estimation/pose_set.hpp"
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

// The thesis's cells on a trace that is not a thesis-pose exploration.
constexpr const char* kNotThesisPoses = "—¹";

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
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s TRACE_FOLDER...\n", argv[0]);
    return 2;
  }
  std::vector<std::pair<fs::path, std::string>> paths;  // trace, its name in the table
  for (int a = 1; a < argc; ++a) {
    for (const auto& entry : fs::recursive_directory_iterator(argv[a])) {
      fs::path truth = entry.path();
      truth.replace_extension(".truth.json");
      if (entry.path().extension() == ".jsonl" && fs::exists(truth)) {
        std::string name =
            (a == 1 ? fs::relative(entry.path(), argv[a])
                    : fs::path(argv[a]).filename() / fs::relative(entry.path(), argv[a]))
                .string();
        paths.emplace_back(entry.path(), name.substr(0, name.size() - 6));  // ".jsonl"
      }
    }
  }
  std::sort(paths.begin(), paths.end(),
            [](const auto& x, const auto& y) { return x.second < y.second; });
  std::fputs(
      "| trace | poses | mass % palpa | thesis | COM mm palpa | thesis | stiffness % palpa | "
      "thesis "
      "| μ_s palpa | thesis | μ_k palpa |\n|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n",
      stdout);
  // [pose set][method][quantity]: |mass %|, |stiffness %|, |μ_s|, worst COM mm
  double sum[2][2][4] = {};
  int count[2][2][4] = {};
  int traces[2] = {};
  for (const auto& [path, name] : paths) {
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
    const bool thesis_poses = pose_set_of(*trace) == PoseSet::kThesis;
    const int set = thesis_poses ? 1 : 0;
    ++traces[set];
    Row rows[2];
    for (int m = 0; m < (thesis_poses ? 2 : 1); ++m) {
      EstimationOptions o;
      o.method = m == 0 ? Method::kPalpa : Method::kThesis;
      rows[m] = row_of(estimate_trace(*trace, path.string(), o), truth);
      const Row& r = rows[m];
      const std::optional<double> values[4] = {r.mass_pct, r.stiffness_pct, r.mu_s, r.com_mm};
      for (int k = 0; k < 4; ++k) {
        if (values[k]) {
          sum[set][m][k] += std::abs(*values[k]);
          ++count[set][m][k];
        }
      }
    }
    auto thesis = [&](const std::string& cell) { return thesis_poses ? cell : kNotThesisPoses; };
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", name.c_str(),
                thesis_poses ? "thesis" : "palpa", fmt(rows[0].mass_pct, 2, true).c_str(),
                thesis(fmt(rows[1].mass_pct, 2, true)).c_str(), com_cell(rows[0]).c_str(),
                thesis(com_cell(rows[1])).c_str(), stiffness_cell(rows[0]).c_str(),
                thesis(stiffness_cell(rows[1])).c_str(), fmt(rows[0].mu_s, 3, true).c_str(),
                thesis(fmt(rows[1].mu_s, 3, true)).c_str(), fmt(rows[0].mu_k, 3, true).c_str());
  }
  auto mean = [&](int set, int m, int k) {
    return count[set][m][k] > 0 ? std::optional<double>(sum[set][m][k] / count[set][m][k])
                                : std::nullopt;
  };
  const char* names[2] = {"palpa-pose traces", "thesis-pose traces"};
  for (int set = 1; set >= 0; --set) {
    auto thesis = [&](const std::optional<double>& v, int digits) {
      return set == 1 ? fmt(v, digits, false) : std::string(kNotThesisPoses);
    };
    std::printf(
        "| **mean \\|error\\|, %d %s** | | **%s** | **%s** | **%s** | **%s** | **%s** | **%s** | "
        "**%s** | **%s** | |\n",
        traces[set], names[set], fmt(mean(set, 0, 0), 2, false).c_str(),
        thesis(mean(set, 1, 0), 2).c_str(), fmt(mean(set, 0, 3), 2, false).c_str(),
        thesis(mean(set, 1, 3), 2).c_str(), fmt(mean(set, 0, 1), 2, false).c_str(),
        thesis(mean(set, 1, 1), 2).c_str(), fmt(mean(set, 0, 2), 3, false).c_str(),
        thesis(mean(set, 1, 2), 3).c_str());
  }
  std::printf(
      "\n¹ not a thesis-pose exploration (estimation/pose_set.hpp: the rotate poses are not "
      "0-10° about one axis): the thesis method is its baseline only on its own poses, and is "
      "not run there.\n");
  return 0;
}
