// Recognition in palpad: the `recognition.model` key (validated by --check-config, a missing or
// corrupt model refused at start with its reason), the recognition kept with a run in the store and
// carried by the `run` result, the `recognize` socket method, and palpactl model train --db on the
// store's finished, labelled runs.
#include <gtest/gtest.h>

#include <signal.h>

#include <nlohmann/json.hpp>

#include <memory>
#include <random>
#include <string>
#include <thread>

#include "config/config.hpp"
#include "daemon/recognition_model.hpp"
#include "estimation/estimate_json.hpp"
#include "estimation/recognition/recognizer.hpp"
#include "process.hpp"
#include "store/store.hpp"
#include "tests/recognition/synthetic.hpp"

namespace palpa::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
namespace rec = palpa::recognition;

constexpr auto kStartTimeout = 60s;

rec::RecognitionConfig small_config() {
  rec::RecognitionConfig c;
  c.forest.n_trees = 30;
  c.samples_per_estimate = 20;
  return c;
}

// A model of the synthetic objects alpha, bravo, charlie and delta (delta is rigid).
void write_model(const fs::path& path) {
  auto m = rec::Recognizer::train(rec::testing::training_set(4, 21), small_config());
  ASSERT_TRUE(m) << m.error().message;
  auto s = m->save(path.string());
  ASSERT_TRUE(s) << s.error().message;
}

// The estimate an exploration of `truth` would give (as palpad stores it).
std::string estimate_json(const rec::testing::Truth& truth, std::mt19937_64& rng,
                          bool with_friction = true) {
  const rec::Features f = rec::testing::draw(truth, rng);
  estimation::Estimate e;
  e.trace = "run";
  e.mass = estimation::MassEstimate{f.mass->value, f.mass->std};
  estimation::StiffnessEstimate s;
  if (!f.rigid) {
    s.model = estimation::StiffnessModel::kLinear;
    s.k = f.stiffness->value;
    s.n = 1.0;
    s.std = f.stiffness->std;
  }
  e.stiffness = s;
  if (with_friction) {
    estimation::FrictionEstimate fr;
    fr.mu_s = f.mu_s->value;
    fr.mu_s_std = f.mu_s->std;
    fr.mu_k = f.mu_k->value;
    fr.mu_k_std = f.mu_k->std;
    e.friction = fr;
  } else {
    e.warnings.push_back("slide: phase not run");
  }
  return estimation::to_json(e).dump();
}

// A store as palpad leaves it: per synthetic object `per_object` finished, labelled runs, then an
// unlabelled finished run, an aborted run and a finished run without friction.
void write_store(const fs::path& db, int per_object, std::uint64_t seed,
                 const std::optional<std::string>& recognition_of_first = std::nullopt) {
  auto store = store::Store::open(db);
  ASSERT_TRUE(store) << store.error().message;
  std::mt19937_64 rng(seed);
  bool first = true;
  auto add = [&](std::optional<std::string> label, store::RunStatus status, std::string estimate) {
    store::RunStart start;
    start.label = std::move(label);
    start.configuration = "cfg";
    auto id = (*store)->begin_run(start);
    ASSERT_TRUE(id) << id.error().message;
    ASSERT_TRUE((*store)->finish_run(
        *id, status,
        status == store::RunStatus::kAborted ? std::optional<std::string>("stopped") : std::nullopt,
        estimate, first ? recognition_of_first : std::nullopt));
    first = false;
  };
  for (const auto& t : rec::testing::synthetic_objects()) {
    for (int i = 0; i < per_object; ++i) {
      add(t.label, store::RunStatus::kFinished, estimate_json(t, rng));
    }
  }
  const auto alpha = rec::testing::synthetic_objects()[0];
  add(std::nullopt, store::RunStatus::kFinished, estimate_json(alpha, rng));
  add(alpha.label, store::RunStatus::kAborted, estimate_json(alpha, rng));
  add(alpha.label, store::RunStatus::kFinished, estimate_json(alpha, rng, false));
}

class Palpad {
 public:
  explicit Palpad(const std::string& extra) : notify_(dir_ / "notify") { config_extra_ = extra; }

  void start() {
    write_file(config(), test_config(socket(), "", config_extra_));
    ChildOptions options;
    options.env["NOTIFY_SOCKET"] = notify_.path().string();
    options.stderr_file = dir_ / "palpad.log";
    child_ = std::make_unique<Child>(
        std::vector<std::string>{palpad_binary().string(), "--config", config().string()}, options);
  }
  bool ready() { return notify_.wait_for("READY=1", kStartTimeout).has_value(); }
  std::optional<int> stop() {
    child_->signal(SIGTERM);
    return child_->wait(30s);
  }
  void signal(int signo) { child_->signal(signo); }
  void set_extra(const std::string& extra) {
    config_extra_ = extra;
    write_file(config(), test_config(socket(), "", config_extra_));
  }
  // Polls the log for `needle`.
  bool log_shows(const std::string& needle, std::chrono::milliseconds timeout = 30s) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (log().find(needle) != std::string::npos) {
        return true;
      }
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }
  fs::path socket() const { return dir_ / "palpad.sock"; }
  fs::path config() const { return dir_ / "palpad.yaml"; }
  fs::path store() const { return dir_ / "palpa.db"; }
  fs::path operator/(const std::string& name) const { return dir_ / name; }
  std::string log() const { return read_file(dir_ / "palpad.log"); }

 private:
  TempDir dir_;
  NotifyListener notify_;
  std::string config_extra_;
  std::unique_ptr<Child> child_;
};

json call(LineClient& c, int id, const std::string& method, const std::string& params) {
  EXPECT_TRUE(c.send(R"({"jsonrpc":"2.0","id":)" + std::to_string(id) + R"(,"method":")" + method +
                     R"(","params":)" + params + "}\n"));
  const auto line = c.read_line();
  return line ? json::parse(*line, nullptr, false) : json("no answer");
}

TEST(DaemonRecognitionConfig, TheModelKeyIsAValidatedPath) {
  TempDir dir;
  write_model(dir / "model.json");
  const std::string base = test_config(dir / "s.sock");
  const auto c = daemon::parse_config(base + "recognition:\n  model: model.json\n", dir.path());
  ASSERT_TRUE(c.recognition.model);
  EXPECT_EQ(*c.recognition.model, dir / "model.json");
  EXPECT_EQ(daemon::parse_config(daemon::to_yaml(c), dir.path()), c);
  EXPECT_FALSE(daemon::parse_config(base, dir.path()).recognition.model);

  // The configuration checks that the file is there; palpad's model loader (start, --check-config,
  // SIGHUP) whether it loads.
  auto error_of = [&](const std::string& extra) -> std::string {
    try {
      const auto parsed = daemon::parse_config(base + extra, dir.path());
      if (auto model = daemon::load_recognition_model(parsed.recognition); !model) {
        return model.error().message;
      }
    } catch (const daemon::ConfigError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(
      error_of("recognition:\n  model: missing.yaml\n"),
      "recognition.model: " + (dir / "missing.yaml").string() + ": cannot open the model file");
  write_file(dir / "v3.yaml", [&] {
    std::string text = read_file(dir / "model.json");
    const auto at = text.find("\"version\": 2,");
    return text.substr(0, at) + "\"version\": 3," + text.substr(at + 13);
  }());
  EXPECT_NE(error_of("recognition:\n  model: v3.yaml\n")
                .find("recognition.model: " + (dir / "v3.yaml").string() +
                      ": model version 3, this palpa reads version 2 only"),
            std::string::npos)
      << error_of("recognition:\n  model: v3.yaml\n");
  write_file(dir / "garbage.yaml", "this: [is not, a model\n");
  EXPECT_NE(error_of("recognition:\n  model: garbage.yaml\n").find("recognition.model: "),
            std::string::npos);
  EXPECT_EQ(error_of("recognition:\n  modle: model.json\n"), "recognition.modle: unknown key");
  EXPECT_EQ(error_of("recognition:\n  model: \"\"\n"), "recognition.model: must not be empty");
}

TEST(DaemonRecognition, CheckConfigAndStartRefuseAMissingModel) {
  TempDir dir;
  write_file(dir / "p.yaml", test_config(dir / "s.sock", "", "recognition:\n  model: gone.yaml\n"));
  auto r = run({palpad_binary().string(), "--check-config", (dir / "p.yaml").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "palpad: " + (dir / "p.yaml").string() + ": recognition.model: " +
                       (dir / "gone.yaml").string() + ": cannot open the model file\n");
  r = run({palpad_binary().string(), "--config", (dir / "p.yaml").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("recognition.model: " + (dir / "gone.yaml").string() +
                       ": cannot open the model file"),
            std::string::npos)
      << r.err;
}

TEST(DaemonRecognition, RecognizeAnswersForAStoredRunAndRunCarriesTheRecognition) {
  TempDir models;
  write_model(models / "model.json");
  Palpad d("recognition:\n  model: " + (models / "model.json").string() + "\n");
  const std::string kept =
      R"({"trace":"run 1","label":"alpha","probability":0.9,"unknown":false,"candidates":[{"label":"alpha","probability":0.9},{"label":"bravo","probability":0.1}],"open_set":{"nearest":"alpha","distance2":1.5,"bound2":18.47}})";
  write_store(d.store(), 2, 77, kept);
  d.start();
  ASSERT_TRUE(d.ready()) << d.log();
  LineClient c(d.socket());
  ASSERT_TRUE(c.connected());

  // Runs 1-2 alpha, 3-4 bravo, 5-6 charlie, 7-8 delta (rigid), 9 unlabelled alpha, 10 aborted, 11
  // no friction.
  const std::vector<std::string> truth{"alpha",   "alpha",   "bravo", "bravo",
                                       "charlie", "charlie", "delta", "delta"};
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const int run = static_cast<int>(i) + 1;
    const json a = call(c, run, "recognize", R"({"run":)" + std::to_string(run) + "}");
    ASSERT_TRUE(a.contains("result")) << a.dump();
    EXPECT_EQ(a["result"]["label"], truth[i]) << a.dump();
    EXPECT_EQ(a["result"]["unknown"], false);
    EXPECT_EQ(a["result"]["run_id"], run);
    EXPECT_EQ(a["result"]["trace"], "run " + std::to_string(run));
    EXPECT_GT(a["result"]["probability"].get<double>(), 0.5);
    EXPECT_EQ(a["result"]["open_set"]["nearest"], truth[i]);
  }
  json a = call(c, 20, "recognize", R"({"run":11})");
  ASSERT_TRUE(a.contains("error")) << a.dump();
  EXPECT_EQ(a["error"]["code"], -32001);
  EXPECT_EQ(a["error"]["message"],
            "recognize: run 11: mu_s: missing (the exploration did not measure it); slide: phase "
            "not run");
  a = call(c, 21, "recognize", R"({"run":99})");
  EXPECT_EQ(a["error"]["code"], -32001) << a.dump();
  EXPECT_EQ(a["error"]["message"], "recognize: run 99: no such run");
  for (const char* bad : {R"({"run":"1"})", R"([1])", R"({"run":1,"x":2})", R"({"id":1,"x":2})"}) {
    a = call(c, 22, "recognize", bad);
    EXPECT_EQ(a["error"]["code"], -32602) << bad << ": " << a.dump();
    EXPECT_EQ(a["error"]["message"],
              R"(recognize: params must be {"id": integer} (or {"run": integer}))");
  }
  // "id", as `run` and `export` take it; "run" is its alias, and both must name the same run.
  a = call(c, 23, "recognize", R"({"id":11})");
  EXPECT_EQ(
      a["error"]["message"],
      "recognize: run 11: mu_s: missing (the exploration did not measure it); slide: phase not run")
      << a.dump();
  a = call(c, 24, "recognize", R"({"id":11,"run":12})");
  EXPECT_EQ(a["error"]["code"], -32602) << a.dump();

  // The run result carries the recognition stored with the run, null where there is none.
  a = call(c, 30, "run", R"({"id":1})");
  EXPECT_EQ(a["result"]["recognition"], json::parse(kept)) << a.dump();
  a = call(c, 31, "run", R"({"id":2})");
  ASSERT_TRUE(a["result"].contains("recognition")) << a.dump();
  EXPECT_EQ(a["result"]["recognition"], nullptr);

  // palpactl shows it under the estimate.
  auto r = run({palpactl_binary().string(), "--socket", d.socket().string(), "run", "1"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("  object       alpha (p 0.90), nearest alpha d2 1.5 (bound 18.5)\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  candidates   alpha 0.90 bravo 0.10\n"), std::string::npos) << r.out;
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonRecognition, WithoutAModelRecognizeSaysSo) {
  Palpad d("");
  write_store(d.store(), 1, 5);
  d.start();
  ASSERT_TRUE(d.ready()) << d.log();
  LineClient c(d.socket());
  const json a = call(c, 1, "recognize", R"({"run":1})");
  EXPECT_EQ(a["error"]["code"], -32001) << a.dump();
  EXPECT_EQ(a["error"]["message"], "recognize: no model configured (recognition.model)");
  EXPECT_EQ(call(c, 2, "run", R"({"id":1})")["result"]["recognition"], nullptr);
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonRecognition, SighupSaysAnotherModelTakesARestartAndRefusesABrokenOne) {
  TempDir models;
  write_model(models / "a.yaml");
  write_model(models / "b.yaml");
  Palpad d("recognition:\n  model: " + (models / "a.yaml").string() + "\n");
  d.start();
  ASSERT_TRUE(d.ready()) << d.log();
  d.set_extra("recognition:\n  model: " + (models / "missing.yaml").string() + "\n");
  d.signal(SIGHUP);
  EXPECT_TRUE(d.log_shows("recognition.model: " + (models / "missing.yaml").string() +
                          ": cannot open the model file; keeping the running configuration"))
      << d.log();
  d.set_extra("recognition:\n  model: " + (models / "b.yaml").string() + "\n");
  d.signal(SIGHUP);
  EXPECT_TRUE(d.log_shows("changes in recognition take effect after a restart")) << d.log();
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonRecognition, ModelTrainDbLearnsTheStoresLabelledFinishedRuns) {
  TempDir dir;
  const fs::path db = dir / "palpa.db";
  write_store(db, 3, 8);
  auto r = run({palpactl_binary().string(), "model", "train", "--db", db.string(), "-o",
                (dir / "m.yaml").string(), "--trees", "30", "--samples", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("trained on 12 explorations of 4 objects"), std::string::npos) << r.out;
  // The runs that cannot teach anything are named with the reason.
  EXPECT_NE(r.err.find("skipped run 13: no label"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("skipped run 14: aborted"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("skipped run 15: mu_s: missing"), std::string::npos) << r.err;
  auto model = rec::Recognizer::load((dir / "m.yaml").string());
  ASSERT_TRUE(model) << model.error().message;
  ASSERT_EQ(model->classes().size(), 4U);
  EXPECT_EQ(model->classes()[0].label, "alpha");
  EXPECT_EQ(model->classes()[0].trials, 3);
  EXPECT_TRUE(model->classes()[3].rigid);

  // Without a path, the store of --config.
  write_file(dir / "p.yaml", test_config(dir / "s.sock"));
  r = run({palpactl_binary().string(), "model", "train", "--db", "--config",
           (dir / "p.yaml").string(), "-o", (dir / "m2.yaml").string(), "--trees", "30",
           "--samples", "20", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out, nullptr, false);
  EXPECT_EQ(j["explorations"], 12) << r.out;
  EXPECT_EQ(j["classes"], json::parse(R"(["alpha","bravo","charlie","delta"])"));

  // The exported features are those the forest saw.
  r = run({palpactl_binary().string(), "model", "features", "--db", db.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json f = json::parse(r.out, nullptr, false);
  ASSERT_EQ(f["explorations"].size(), 12U) << r.out;
  EXPECT_EQ(f["explorations"][0]["name"], "run 1");
  EXPECT_EQ(f["explorations"][0]["label"], "alpha");
  EXPECT_NEAR(f["explorations"][0]["value"][0].get<double>(), std::log(0.15), 0.02);
  EXPECT_EQ(f["palpa"]["n_trees"], rec::RecognitionConfig{}.forest.n_trees);
  EXPECT_EQ(f["thesis"]["n_trees"], 15);

  // No store, or one with nothing to learn: a clear failure, and palpactl never creates the file.
  r = run({palpactl_binary().string(), "model", "train", "--db", (dir / "none.db").string(), "-o",
           (dir / "m3.yaml").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("store " + (dir / "none.db").string() + ": no such file"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "none.db"));
  EXPECT_FALSE(fs::exists(dir / "m3.yaml"));
  {
    auto empty = store::Store::open(dir / "empty.db");
    ASSERT_TRUE(empty);
  }
  r = run({palpactl_binary().string(), "model", "train", "--db", (dir / "empty.db").string(), "-o",
           (dir / "m3.yaml").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no finished, labelled run with the features recognition needs"),
            std::string::npos)
      << r.err;
  r = run({palpactl_binary().string(), "model", "train", "-o", (dir / "m3.yaml").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

}  // namespace
}  // namespace palpa::test
