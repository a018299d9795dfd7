// palpactl model train (--traces DIR | --db [STORE]) -o MODEL, palpactl model evaluate --traces DIR
// and palpactl model features (--traces DIR | --db [STORE]): the recogniser
// (estimation/recognition, docs/recognition.md) trained and cross-validated on labelled
// explorations, offline, and the feature vectors it sees (for tools/bench/recognition_sklearn.py).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "estimation/estimate_json.hpp"
#include "estimation/recognition/evaluation.hpp"
#include "estimation/recognition/from_estimate.hpp"
#include "estimation/recognition/recognition_json.hpp"
#include "estimation/recognition/recognizer.hpp"
#include "estimation/trace.hpp"
#include "store/store.hpp"
#include "tools/palpactl/command.hpp"

namespace {

namespace fs = std::filesystem;
namespace rec = palpa::recognition;
using nlohmann::json;

constexpr const char* kDefaultConfig = "/etc/palpa/palpad.yaml";

struct ModelOptions {
  std::string traces;
  bool db = false;
  std::string db_path;  // empty: the store of the configuration
  std::string config;   // empty: kDefaultConfig when it exists, else palpad's default store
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
  app.add_option("--max-depth", o.max_depth, "palpa forest: maximum depth")
      ->check(CLI::Range(1, 20));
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
palpa::Result<std::vector<rec::LabelledFeatures>> load_traces(
    const std::string& dir, std::vector<std::string>& skipped,
    std::vector<std::string>* names = nullptr) {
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
    if (names != nullptr) {
      names->push_back(fs::relative(p, dir, ec).string());
    }
  }
  if (out.empty()) {
    return palpa::fail(dir + ": no labelled trace with the features recognition needs");
  }
  return out;
}

// The store --db names: the path given, else store.database of --config FILE, else of the default
// configuration when it exists, else palpad's default store.
palpa::Result<std::string> store_path(const ModelOptions& o) {
  if (!o.db_path.empty()) {
    return o.db_path;
  }
  std::error_code ec;
  const std::string config = o.config.empty() ? kDefaultConfig : o.config;
  if (o.config.empty() && !fs::exists(config, ec)) {
    return palpa::daemon::StoreConfig{}.database.string();
  }
  try {
    // The model file may be the one being trained: it need not exist yet.
    return palpa::daemon::load_config(config, palpa::daemon::ModelFile::kMayBeMissing)
        .store.database.string();
  } catch (const palpa::daemon::ConfigError& e) {
    return palpa::fail(config + ": " + e.what());
  }
}

// The finished, labelled runs of palpad's store, read-only (palpad may be writing it), each with
// the estimate palpad stored for it. Runs that are not finished, have no label, no estimate or lack
// a feature are skipped with the reason in `skipped`.
palpa::Result<std::vector<rec::LabelledFeatures>> load_store(
    const std::string& path, std::vector<std::string>& skipped,
    std::vector<std::string>* names = nullptr) {
  auto reader = palpa::store::StoreReader::open(path);
  if (!reader) {
    return palpa::fail(reader.error().message);
  }
  auto runs = (*reader)->list_runs();
  if (!runs) {
    return palpa::fail("store " + path + ": " + runs.error().message);
  }
  std::vector<rec::LabelledFeatures> out;
  for (const auto& run : *runs) {
    const std::string name = "run " + std::to_string(run.id);
    if (run.status != palpa::store::RunStatus::kFinished) {
      skipped.push_back(name + ": " + palpa::store::to_string(run.status));
      continue;
    }
    if (!run.label || run.label->empty()) {
      skipped.push_back(name + ": no label (explore --label NAME)");
      continue;
    }
    if (!run.estimate_json) {
      skipped.push_back(name + ": no estimate");
      continue;
    }
    auto estimate =
        palpa::estimation::estimate_from_json(json::parse(*run.estimate_json, nullptr, false));
    if (!estimate) {
      skipped.push_back(name + ": stored estimate unreadable: " + estimate.error().message);
      continue;
    }
    const auto features = rec::features_from(*estimate);
    if (auto s = rec::scale(features); !s) {
      skipped.push_back(name + ": " + s.error().message);
      continue;
    }
    out.push_back({*run.label, features});
    if (names != nullptr) {
      names->push_back(name);
    }
  }
  if (out.empty()) {
    return palpa::fail("store " + path +
                       ": no finished, labelled run with the features recognition needs");
  }
  return out;
}

palpa::Result<std::vector<rec::LabelledFeatures>> load_examples(
    const ModelOptions& o, std::vector<std::string>& skipped,
    std::vector<std::string>* names = nullptr) {
  if (!o.db) {
    return load_traces(o.traces, skipped, names);
  }
  auto path = store_path(o);
  if (!path) {
    return palpa::fail(path.error());
  }
  return load_store(*path, skipped, names);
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

std::string pad(const std::string& s, std::size_t width) {
  return s.size() < width ? std::string(width - s.size(), ' ') + s : s;
}

void print_confusion(std::ostream& out, const rec::ClosedSetEvaluation& ev,
                     const std::string& title) {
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
  auto data = load_examples(o, skipped);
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
        per[open_ev->classes[c]] = {
            {"unknown_share", open_ev->unknown_share[c]},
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
    out << "; the thesis column is its forest's label, as the thesis had no unknown, on what "
           "the thesis measured: mass, stiffness, mu_s, no mu_k";
  }
  out << ")\nknown explorations wrongly called unknown: " << palpa_ev->wrongly_unknown << " of "
      << palpa_ev->tests << '\n';
  if (open_ev) {
    out << "\nleave-one-object-out (open set)\n";
    row("left out", "unknown", "known wrongly", "");
    for (std::size_t c = 0; c < open_ev->classes.size(); ++c) {
      row(open_ev->classes[c], pct(open_ev->unknown_share[c]), pct(open_ev->known_unknown_share[c]),
          "");
    }
    row("mean", pct(open_ev->mean_unknown_share), pct(open_ev->known_wrongly_unknown_share), "");
    out << "(" << open_ev->unknown_tests << " tests of left-out objects, " << open_ev->known_tests
        << " of held-out trials of known ones)\n";
  }
  return palpactl::kOk;
}

// One JSON object (docs/recognition.md, "Feature export"): the scaled feature vectors with their
// spreads and the hyperparameters of both methods, so that another implementation (the
// scikit-learn comparison in tools/bench) trains on exactly what palpa's forest sees.
int run_features(const ModelOptions& o) {
  std::vector<std::string> skipped;
  std::vector<std::string> names;
  auto data = load_examples(o, skipped, &names);
  print_skipped(skipped);
  if (!data) {
    std::cerr << "palpactl model features: " << data.error().message << '\n';
    return palpactl::kFailed;
  }
  json rows = json::array();
  for (std::size_t i = 0; i < data->size(); ++i) {
    auto x = rec::scale((*data)[i].features);  // checked by the loader
    json value = json::array();
    json spread = json::array();
    for (int j = 0; j < rec::kFeatureCount; ++j) {
      value.push_back(x->value[j]);
      spread.push_back(x->std[j]);
    }
    rows.push_back(
        {{"name", names[i]}, {"label", (*data)[i].label}, {"value", value}, {"std", spread}});
  }
  json features = json::array();
  for (auto n : rec::kFeatureNames) {
    features.push_back(std::string(n));
  }
  std::cout << json{{"features", features},
                    {"rigid_log_stiffness", rec::kRigidLogStiffness},
                    {"palpa", rec::config_json<json>(palpa_config(o))},
                    {"thesis", rec::config_json<json>(thesis_config(o))},
                    {"explorations", rows},
                    {"skipped", skipped}}
                   .dump()
            << '\n';
  return palpactl::kOk;
}

std::function<int()> setup(CLI::App& app, const palpactl::GlobalOptions& global) {
  auto o = std::make_shared<ModelOptions>();
  app.description("offline: train the recogniser, or cross-validate it on labelled traces");
  app.require_subcommand(1);

  auto* train = app.add_subcommand("train", "train the recogniser and write the model file");
  train->fallthrough();  // --json after the subcommand belongs to `model`
  // --db [STORE]: the finished, labelled runs of palpad's store (read-only).
  auto add_sources = [&o](CLI::App& cmd) {
    auto* traces = cmd.add_option("--traces", o->traces, "folder of labelled palpa-trace v1 files");
    auto* db =
        cmd.add_option("--db", o->db_path,
                       "palpad's store: the finished runs with a label (default: store.database "
                       "of --config)")
            ->expected(0, 1);
    traces->excludes(db);
    cmd.add_option("--config", o->config,
                   std::string("palpad configuration naming the store (default ") + kDefaultConfig +
                       " when it exists, else /var/lib/palpa/palpa.db)")
        ->needs(db);
    return db;
  };
  auto* train_db = add_sources(*train);
  train->add_option("-o,--output", o->output, "the model file to write")->required();
  train->add_option("--method", o->method, "palpa (default) or thesis (the baseline)")
      ->check(CLI::IsMember({"palpa", "thesis"}));
  add_config_options(*train, *o);

  auto* evaluate = app.add_subcommand("evaluate", "leave-one-trial-out cross-validation");
  evaluate->fallthrough();
  evaluate->add_option("--traces", o->traces, "folder of labelled palpa-trace v1 files")
      ->required();
  evaluate
      ->add_option("--method", o->method,
                   "palpa (default), or thesis: the thesis baseline (mass, stiffness, mu_s; no "
                   "mu_k) beside palpa")
      ->check(CLI::IsMember({"palpa", "thesis"}));
  evaluate->add_flag("--open-set", o->open_set,
                     "also leave each object out: how often it comes back unknown");
  add_config_options(*evaluate, *o);

  auto* features = app.add_subcommand(
      "features",
      "the scaled feature vectors and hyperparameters as one JSON object (for comparisons)");
  features->fallthrough();
  auto* features_db = add_sources(*features);
  add_config_options(*features, *o);

  return [o, train, evaluate, features, train_db, features_db, &global]() -> int {
    for (auto [cmd, db] : {std::pair{train, train_db}, std::pair{features, features_db}}) {
      if (!cmd->parsed()) {
        continue;
      }
      o->db = db->count() > 0;
      if (o->traces.empty() && !o->db) {
        std::cerr << "palpactl model " << cmd->get_name()
                  << ": give --traces DIR or --db [STORE]\n";
        return palpactl::kUsage;
      }
      return cmd == train ? run_train(*o, global) : run_features(*o);
    }
    if (evaluate->parsed()) {
      return run_evaluate(*o, global);
    }
    return palpactl::kUsage;
  };
}

}  // namespace

PALPACTL_COMMAND("model", setup);
