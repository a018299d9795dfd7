// palpactl model train with a configuration whose recognition model is the file about to be
// trained: palpactl reads the configuration for its store and must not require the model to exist
// (issue 15). The store is written here from the recognition traces (tests/data/traces/recognition)
// as palpad leaves it: one finished, labelled run per trace with the estimate palpad stores.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "estimation/estimate_json.hpp"
#include "estimation/estimate_trace.hpp"
#include "estimation/trace.hpp"
#include "store/store.hpp"
#include "tests/daemon/process.hpp"

namespace palpa::test {
namespace {

namespace fs = std::filesystem;

const fs::path kTraces = fs::path(PALPA_TEST_DATA_DIR) / "traces" / "recognition";

// A store of finished runs, each labelled and with the estimate of one recognition trace.
int write_store(const fs::path& db) {
  auto store = store::Store::open(db);
  EXPECT_TRUE(store) << store.error().message;
  if (!store) {
    return 0;
  }
  int runs = 0;
  for (const auto& entry : fs::directory_iterator(kTraces)) {
    if (entry.path().extension() != ".jsonl") {
      continue;
    }
    std::ifstream in(entry.path());
    auto trace = estimation::read_trace(in);
    EXPECT_TRUE(trace) << entry.path() << ": " << trace.error().message;
    if (!trace || !trace->header.label) {
      continue;
    }
    store::RunStart start;
    start.label = trace->header.label;
    start.configuration = "cfg";
    auto id = (*store)->begin_run(start);
    EXPECT_TRUE(id) << id.error().message;
    const auto estimate = estimation::estimate_trace(*trace, entry.path().filename().string());
    EXPECT_TRUE((*store)->finish_run(*id, store::RunStatus::kFinished, std::nullopt,
                                     estimation::to_json(estimate).dump(), std::nullopt));
    ++runs;
  }
  return runs;
}

TEST(PalpactlModelTrain, WritesTheConfiguredModelThatDoesNotExistYet) {
  TempDir dir;
  const fs::path db = dir / "palpa.db";
  const fs::path model = dir / "model.json";
  const int runs = write_store(db);
  ASSERT_GT(runs, 0);
  write_file(dir / "p.yaml", test_config(dir / "s.sock", "",
                                         "store:\n  database: " + db.string() +
                                             "\nrecognition:\n  model: model.json\n"));
  ASSERT_FALSE(fs::exists(model));

  // The store of --config, into the configuration's own model file.
  auto r = run({palpactl_binary().string(), "model", "train", "--db", "--config",
                (dir / "p.yaml").string(), "-o", model.string(), "--trees", "20", "--samples", "10",
                "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(model));
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  EXPECT_EQ(j["explorations"], runs) << r.out;

  // From traces: the configuration is not read at all.
  fs::remove(model);
  r = run({palpactl_binary().string(), "model", "train", "--traces", kTraces.string(), "-o",
           model.string(), "--trees", "20", "--samples", "10"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(model));

  // A configuration that is broken otherwise is still refused, with its reason.
  write_file(
      dir / "bad.yaml",
      test_config(dir / "s.sock", "", "store:\n  database: " + db.string() + "\n  databse: x\n"));
  r = run({palpactl_binary().string(), "model", "train", "--db", "--config",
           (dir / "bad.yaml").string(), "-o", (dir / "m2.yaml").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("store.databse: unknown key"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "m2.yaml"));
}

}  // namespace
}  // namespace palpa::test
