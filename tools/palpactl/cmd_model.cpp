// palpactl model train (--traces DIR | --db) -o MODEL and palpactl model evaluate --traces DIR:
// the recogniser (estimation/recognition, docs/recognition.md) trained and cross-validated on
// labelled explorations, offline.
#include <sqlite3.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "estimation/recognition/evaluation.hpp"
#include "estimation/recognition/from_estimate.hpp"
#include "estimation/recognition/recognizer.hpp"
#include "estimation/trace.hpp"
#include "tools/palpactl/command.hpp"

namespace {

namespace fs = std::filesystem;
namespace rec = palpa::recognition;
using nlohmann::json;

constexpr const char* kDefaultStore = "/var/lib/palpa/palpa.db";

struct ModelOptions {
  std::string traces;
  bool db = false;
  std::string db_path = kDefaultStore;
  std::string output;
  std::string method = "palpa";
  bool open_set = false;
  std::uint64_t seed = 1;
  int trees = rec::RecognitionConfig{}.forest.n_trees;
  int max_depth = rec::RecognitionConfig{}.forest.max_depth;
  int min_sample_count = rec::RecognitionConfig{}.forest.min_sample_count;
  int active_vars = rec::RecognitionConfig{}.forest.active_var_count;
  int samples = rec::RecognitionConfig{}.samples_per_estimate;
  double quantile = rec::RecognitionConfig{}.open_set_quantile;
};

rec::RecognitionConfig palpa_config(const ModelOptions& o) {
  rec::RecognitionConfig c;
  c.forest = rec::ForestParams{o.trees, o.max_depth, o.min_sample_count, o.active_vars};
  c.samples_per_estimate = o.samples;
  c.open_set_quantile = o.quantile;
  c.seed = o.seed;
  return c;
}

rec::RecognitionConfig thesis_config(const ModelOptions& o) {
  auto c = rec::RecognitionConfig::thesis();
  c.open_set_quantile = o.quantile;
  c.seed = o.seed;
  return c;
}

void add_config_options(CLI::App& app, ModelOptions& o) {
  app.add_option("--seed", o.seed, "seed of the augmentation and the forest");
  app.add_option("--trees", o.trees, "palpa forest: number of trees")->check(CLI::Range(1, 10000));
  app.add_option("--max-depth", o.max_depth, "palpa forest: maximum depth")->check(CLI::Range(1, 20));
  app.add_option("--min-sample-count", o.min_sample_count, "palpa forest: smallest node split")
      ->check(CLI::PositiveNumber);
  app.add_option("--active-vars", o.active_vars, "palpa forest: features tried per split")
      ->check(CLI::Range(1, rec::kFeatureCount));
  app.add_option("--samples", o.samples, "palpa augmentation: samples per estimate")
      ->check(CLI::Range(1, 100000));
  app.add_option("--open-set-quantile", o.quantile,
                 "chi-squared probability of the open-set bound (<= 0: no unknown)");
}

// Every *.jsonl under `dir` (sorted by path, so that a trial's index is stable) with a label,
// through the estimators. Traces without a label or without the features recognition needs are
// skipped with the reason in `skipped`.
palpa::Result<std::vector<rec::LabelledFeatures>> load_traces(const std::string& dir,
                                                              std::vector<std::string>& skipped) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return palpa::fail(dir + ": not a directory");
  }
  std::vector<fs::path> paths;
  for (const auto& entry : fs::recursive_directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".jsonl") {
      paths.push_back(entry.path());
    }
  }
  if (ec) {
    return palpa::fail(dir + ": " + ec.message());
  }
  std::sort(paths.begin(), paths.end());
  std::vector<rec::LabelledFeatures> out;
  for (const auto& p : paths) {
    std::ifstream in(p);
    if (!in) {
      skipped.push_back(p.string() + ": cannot open");
      continue;
    }
    auto trace = palpa::estimation::read_trace(in);
    if (!trace) {
      skipped.push_back(p.string() + ": " + trace.error().message);
      continue;
    }
    auto tf = rec::features_of_trace(*trace, p.string());
    if (!tf.label) {
      skipped.push_back(p.string() + ": no label in the header");
      continue;
    }
    if (auto s = rec::scale(tf.features); !s) {
      skipped.push_back(p.string() + ": " + s.error().message);
      continue;
    }
    out.push_back({*tf.label, tf.features});
  }
  if (out.empty()) {
    return palpa::fail(dir + ": no labelled trace with the features recognition needs");
  }
  return out;
}

// The daemon's store: runs are read from there once the store keeps them. Until a store with a
// `runs` table exists this says clearly what it found.
palpa::Result<std::vector<rec::LabelledFeatures>> load_store(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return palpa::fail("no store at " + path + " (palpad has recorded no runs there; use --traces DIR)");
  }
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  std::unique_ptr<sqlite3, decltype(&sqlite3_close)> guard(db, &sqlite3_close);
  if (rc != SQLITE_OK) {
    return palpa::fail("cannot open the store " + path + ": " + (db ? sqlite3_errmsg(db) : "out of memory"));
  }
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'runs'",
                         -1, &stmt, nullptr) != SQLITE_OK) {
    return palpa::fail(path + ": not a readable SQLite store: " + sqlite3_errmsg(db));
  }
  std::unique_ptr<sqlite3_stmt, decltype(&sqlite3_finalize)> sguard(stmt, &sqlite3_finalize);
  const bool has_runs = sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_int(stmt, 0) > 0;
  if (!has_runs) {
    return palpa::fail("the store " + path + " has no runs (no 'runs' table); use --traces DIR");
  }
  return palpa::fail("the store " + path +
                     " keeps runs in a layout this palpactl cannot read; export them with "
                     "'palpactl export ID' into a folder and use --traces DIR");
}

void print_skipped(const std::vector<std::string>& skipped) {
  for (const auto& s : skipped) {
    std::cerr << "palpactl model: skipped " << s << '\n';
  }
}

std::string pct(double share) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%5.1f %%", 100.0 * share);
  return buf;
}

std::string pad(std::string s, std::size_t width) {
  return s.size() < width ? std::string(width - s.size(), ' ') + s : s;
}

void print_confusion(std::ostream& out, const rec::ClosedSetEvaluation& ev, const std::string& title) {
  std::size_t w = 8;
  for (const auto& c : ev.classes) {
    w = std::max(w, c.size() + 1);
  }
  out << title << " (rows: truth, columns: recognised)\n" << std::string(w, ' ');
  for (const auto& c : ev.classes) {
    out << pad(c, w);
  }
  out << pad("unknown", w) << '\n';
  for (std::size_t r = 0; r < ev.classes.size(); ++r) {
    out << ev.classes[r] << std::string(w - ev.classes[r].size(), ' ');
    for (int v : ev.gated[r]) {
      out << pad(std::to_string(v), w);
    }
    out << '\n';
  }
}

json closed_json(const rec::ClosedSetEvaluation& ev, const std::string& method) {
  json per = json::object();
  json forest = json::object();
  for (std::size_t c = 0; c < ev.classes.size(); ++c) {
    per[ev.classes[c]] = ev.gated_accuracy[c];
    forest[ev.classes[c]] = ev.forest_accuracy[c];
  }
  return {{"method", method},
          {"classes", ev.classes},
          {"confusion", ev.gated},
          {"accuracy", per},
          {"mean_accuracy", ev.mean_gated_accuracy},
          {"forest_accuracy", forest},
          {"forest_mean_accuracy", ev.mean_forest_accuracy},
          {"mean_true_probability", ev.mean_true_probability},
          {"tests", ev.tests},
          {"wrongly_unknown", ev.wrongly_unknown}};
}

int run_train(const ModelOptions& o, const palpactl::GlobalOptions& global) {
  std::vector<std::string> skipped;
  auto data = o.db ? load_store(o.db_path) : load_traces(o.traces, skipped);
  print_skipped(skipped);
  if (!data) {
    std::cerr << "palpactl model train: " << data.error().message << '\n';
    return palpactl::kFailed;
  }
  const auto config = o.method == "thesis" ? thesis_config(o) : palpa_config(o);
  auto model = rec::Recognizer::train(*data, config);
  if (!model) {
    std::cerr << "palpactl model train: " << model.error().message << '\n';
    return palpactl::kFailed;
  }
  if (auto s = model->save(o.output); !s) {
    std::cerr << "palpactl model train: " << s.error().message << '\n';
    return palpactl::kFailed;
  }
  std::vector<std::string> labels;
  for (const auto& c : model->classes()) {
    labels.push_back(c.label);
  }
  if (global.json) {
    std::cout << json{{"model", o.output},
                      {"method", o.method},
                      {"classes", labels},
                      {"explorations", data->size()},
                      {"training_samples", model->info().training_samples},
                      {"skipped", skipped}}
                     .dump()
              << '\n';
  } else {
    std::cout << "trained on " << data->size() << " explorations of " << labels.size()
              << " objects (" << model->info().training_samples << " samples, method " << o.method
              << "), written to " << o.output << '\n';
    for (const auto& c : model->classes()) {
      std::cout << "  " << c.label << ": " << c.trials << " trials\n";
    }
  }
  return palpactl::kOk;
}

int run_evaluate(const ModelOptions& o, const palpactl::GlobalOptions& global) {
  std::vector<std::string> skipped;
  auto data = load_traces(o.traces, skipped);
  print_skipped(skipped);
  if (!data) {
    std::cerr << "palpactl model evaluate: " << data.error().message << '\n';
    return palpactl::kFailed;
  }
  auto palpa_ev = rec::leave_one_trial_out(*data, palpa_config(o));
  if (!palpa_ev) {
    std::cerr << "palpactl model evaluate: " << palpa_ev.error().message << '\n';
    return palpactl::kFailed;
  }
  std::optional<rec::ClosedSetEvaluation> thesis_ev;
  if (o.method == "thesis") {
    auto t = rec::leave_one_trial_out(*data, thesis_config(o));
    if (!t) {
      std::cerr << "palpactl model evaluate: thesis baseline: " << t.error().message << '\n';
      return palpactl::kFailed;
    }
    thesis_ev = std::move(*t);
  }
  std::optional<rec::OpenSetEvaluation> open_ev;
  if (o.open_set) {
    auto e = rec::leave_one_object_out(*data, palpa_config(o));
    if (!e) {
      std::cerr << "palpactl model evaluate: open set: " << e.error().message << '\n';
      return palpactl::kFailed;
    }
    open_ev = std::move(*e);
  }

  if (global.json) {
    json out = closed_json(*palpa_ev, "palpa");
    out["explorations"] = data->size();
    out["skipped"] = skipped;
    if (thesis_ev) {
      out["thesis"] = closed_json(*thesis_ev, "thesis");
    }
    if (open_ev) {
      json per = json::object();
      for (std::size_t c = 0; c < open_ev->classes.size(); ++c) {
        per[open_ev->classes[c]] = {{"unknown_share", open_ev->unknown_share[c]},
                                    {"known_wrongly_unknown_share", open_ev->known_unknown_share[c]}};
      }
      out["open_set"] = {{"left_out", per},
                         {"mean_unknown_share", open_ev->mean_unknown_share},
                         {"known_wrongly_unknown_share", open_ev->known_wrongly_unknown_share},
                         {"unknown_tests", open_ev->unknown_tests},
                         {"known_tests", open_ev->known_tests}};
    }
    std::cout << out.dump() << '\n';
    return palpactl::kOk;
  }

  auto& out = std::cout;
  out << "leave-one-trial-out: " << data->size() << " explorations of " << palpa_ev->classes.size()
      << " objects\n\n";
  print_confusion(out, *palpa_ev, "palpa");
  if (thesis_ev) {
    out << '\n';
    print_confusion(out, *thesis_ev, "thesis baseline");
  }
  int w = 12;
  for (const auto& c : palpa_ev->classes) {
    w = std::max(w, static_cast<int>(c.size()) + 2);
  }
  char line[256];
  auto row = [&](const std::string& name, const std::string& a, const std::string& b,
                 const std::string& c) {
    std::snprintf(line, sizeof line, "%-*s %13s %13s %13s\n", w, name.c_str(), a.c_str(), b.c_str(),
                  c.c_str());
    out << line;
  };
  out << '\n';
  row("accuracy", "palpa", "forest only", thesis_ev ? "thesis" : "");
  for (std::size_t c = 0; c < palpa_ev->classes.size(); ++c) {
    row(palpa_ev->classes[c], pct(palpa_ev->gated_accuracy[c]), pct(palpa_ev->forest_accuracy[c]),
        thesis_ev ? pct(thesis_ev->forest_accuracy[c]) : "");
  }
  row("mean", pct(palpa_ev->mean_gated_accuracy), pct(palpa_ev->mean_forest_accuracy),
      thesis_ev ? pct(thesis_ev->mean_forest_accuracy) : "");
  row("p(true)", pct(palpa_ev->mean_true_probability), "",
      thesis_ev ? pct(thesis_ev->mean_true_probability) : "");
  out << "(p(true): mean forest probability of the true object";
  if (thesis_ev) {
    out << "; the thesis column is its forest's label, as the thesis had no unknown";
  }
  out << ")\nknown explorations wrongly called unknown: " << palpa_ev->wrongly_unknown << " of "
      << palpa_ev->tests << '\n';
  if (open_ev) {
    out << "\nleave-one-object-out (open set)\n";
    row("left out", "unknown", "known wrongly", "");
    for (std::size_t c = 0; c < open_ev->classes.size(); ++c) {
      row(open_ev->classes[c], pct(open_ev->unknown_share[c]), pct(open_ev->known_unknown_share[c]), "");
    }
    row("mean", pct(open_ev->mean_unknown_share), pct(open_ev->known_wrongly_unknown_share), "");
    out << "(" << open_ev->unknown_tests << " tests of left-out objects, " << open_ev->known_tests
        << " of held-out trials of known ones)\n";
  }
  return palpactl::kOk;
}

std::function<int()> setup(CLI::App& app, const palpactl::GlobalOptions& global) {
  auto o = std::make_shared<ModelOptions>();
  app.description("offline: train the recogniser, or cross-validate it on labelled traces");
  app.require_subcommand(1);

  auto* train = app.add_subcommand("train", "train the recogniser and write the model file");
  train->fallthrough();  // --json after the subcommand belongs to `model`
  auto* traces = train->add_option("--traces", o->traces, "folder of labelled palpa-trace v1 files");
  auto* db = train->add_flag("--db", o->db, "the runs stored by palpad");
  traces->excludes(db);
  train->add_option("--db-path", o->db_path, std::string("the store (default ") + kDefaultStore + ")")
      ->needs(db);
  train->add_option("-o,--output", o->output, "the model file to write")->required();
  train->add_option("--method", o->method, "palpa (default) or thesis (the baseline)")
      ->check(CLI::IsMember({"palpa", "thesis"}));
  add_config_options(*train, *o);

  auto* evaluate = app.add_subcommand("evaluate", "leave-one-trial-out cross-validation");
  evaluate->fallthrough();
  evaluate->add_option("--traces", o->traces, "folder of labelled palpa-trace v1 files")->required();
  evaluate->add_option("--method", o->method,
                       "palpa (default), or thesis: the thesis baseline beside palpa")
      ->check(CLI::IsMember({"palpa", "thesis"}));
  evaluate->add_flag("--open-set", o->open_set,
                     "also leave each object out: how often it comes back unknown");
  add_config_options(*evaluate, *o);

  return [o, train, evaluate, &global]() -> int {
    if (train->parsed()) {
      if (o->traces.empty() && !o->db) {
        std::cerr << "palpactl model train: give --traces DIR or --db\n";
        return palpactl::kUsage;
      }
      return run_train(*o, global);
    }
    if (evaluate->parsed()) {
      return run_evaluate(*o, global);
    }
    return palpactl::kUsage;
  };
}

}  // namespace

PALPACTL_COMMAND("model", setup);
