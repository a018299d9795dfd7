#include "store/store.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "estimation/trace.hpp"

namespace palpa::store {
namespace {

namespace fs = std::filesystem;
using estimation::Event;
using estimation::EventKind;
using estimation::Phase;
using estimation::Sample;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("palpa_store_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    db_ = dir_ / "palpa.db";
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<Store> open(StoreOptions options = {}) {
    auto s = Store::open(db_, options);
    EXPECT_TRUE(s.ok()) << (s ? "" : s.error().message);
    return s ? std::move(*s) : nullptr;
  }

  // Runs one SQL query on a connection of the test's own and returns the first column of the first
  // row as text.
  std::string query(const std::string& sql) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open(db_.c_str(), &db), SQLITE_OK);
    sqlite3_stmt* s = nullptr;
    std::string out;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) == SQLITE_OK &&
        sqlite3_step(s) == SQLITE_ROW) {
      const auto* p = sqlite3_column_text(s, 0);
      out = p != nullptr ? reinterpret_cast<const char*>(p) : "NULL";
    }
    sqlite3_finalize(s);
    sqlite3_close(db);
    return out;
  }

  fs::path dir_;
  fs::path db_;
};

Sample make_sample(int i) {
  Sample s;
  s.t = 0.001 * i + 1.0 / 3.0;  // digits that a lossy number format would change
  s.phase = i < 10 ? Phase::kContact : Phase::kRotate;
  s.step = i / 10;
  if (s.phase == Phase::kRotate) {
    s.rotation = Eigen::Matrix3d::Identity();
  }
  s.width = 0.05 - 1e-5 * i;
  s.grip = 5.0 + 0.1 * i;
  s.f1 << 0.01 * i, -0.73, -5.01, 0.002, 0.001, 1e-17;
  s.f2 << -0.02, -0.74, -4.98 + 0.001 * i, -0.001, 0.002, 0.0;
  if (i % 3 == 0) {
    s.q = Eigen::Matrix<double, 7, 1>::Constant(0.1 * i);
  }
  return s;
}

estimation::TraceHeader make_header() {
  estimation::TraceHeader h;
  h.d_offset = 0.0123;
  h.label = "denkmit_m";
  h.created = "2026-12-13T10:00:00Z";
  h.source = "store_test";
  return h;
}

// A run with 30 samples and events between them; returns the trace a palpa-trace writer would make.
estimation::Trace write_run(Store& store, std::int64_t run) {
  estimation::Trace expected;
  expected.header = make_header();
  for (int i = 0; i < 30; ++i) {
    if (i % 10 == 0) {
      Event e;
      e.t = make_sample(i).t;
      e.kind = EventKind::kPhaseStart;
      e.phase = make_sample(i).phase;
      e.sample_index = expected.samples.size();
      EXPECT_TRUE(store.append_event(run, e));
      expected.events.push_back(e);
    }
    const Sample s = make_sample(i);
    EXPECT_TRUE(store.append_sample(run, s));
    expected.samples.push_back(s);
  }
  Event abort;
  abort.t = 1.0;
  abort.kind = EventKind::kAbort;
  abort.reason = "fingertip 2 stream lost";
  abort.sample_index = expected.samples.size();
  EXPECT_TRUE(store.append_event(run, abort));
  expected.events.push_back(abort);
  return expected;
}

TEST_F(StoreTest, ExportIsTheTraceWriterOutputByteForByteAndReadsBackExactly) {
  auto store = open();
  ASSERT_TRUE(store);
  RunStart start{"denkmit_m", "fri:\n  port: 30200\n", "/tmp/run1.pcapng", make_header()};
  auto run = store->begin_run(start);
  ASSERT_TRUE(run.ok()) << run.error().message;
  const estimation::Trace expected = write_run(*store, *run);
  const std::string estimate = R"({"trace":"1","mass":{"value":0.28,"std":0.001}})";
  ASSERT_TRUE(
      store->finish_run(*run, RunStatus::kAborted, "fingertip 2 stream lost", estimate).ok());

  std::ostringstream reference;
  ASSERT_TRUE(estimation::write_trace(reference, expected).ok());
  std::ostringstream exported;
  ASSERT_TRUE(store->export_trace(*run, exported).ok());
  EXPECT_EQ(exported.str(), reference.str());

  std::istringstream in(exported.str());
  auto back = estimation::read_trace(in);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->samples.size(), expected.samples.size());
  for (std::size_t i = 0; i < expected.samples.size(); ++i) {
    EXPECT_EQ(back->samples[i].t, expected.samples[i].t);
    EXPECT_EQ(back->samples[i].f1, expected.samples[i].f1);
    EXPECT_EQ(back->samples[i].width, expected.samples[i].width);
  }
  ASSERT_EQ(back->events.size(), 4U);
  EXPECT_EQ(back->events[3].reason, "fingertip 2 stream lost");
  EXPECT_EQ(back->events[2].sample_index, 20U);

  auto info = store->get_run(*run);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->label, "denkmit_m");
  EXPECT_EQ(info->status, RunStatus::kAborted);
  EXPECT_EQ(info->reason, "fingertip 2 stream lost");
  EXPECT_EQ(info->configuration, start.configuration);
  EXPECT_EQ(info->capture_path, "/tmp/run1.pcapng");
  EXPECT_EQ(info->estimate_json, estimate);
  EXPECT_EQ(info->samples, 30);
  EXPECT_EQ(info->events, 4);
  EXPECT_TRUE(info->ended.has_value());
  EXPECT_EQ(info->started.size(), std::string("2026-12-13T10:00:00.123Z").size());

  const StoreStats st = store->stats();
  EXPECT_EQ(st.appended, 34U);
  EXPECT_EQ(st.written, 34U);
  EXPECT_EQ(st.dropped_queue_full + st.rejected + st.lost_write_error, 0U);
}

TEST_F(StoreTest, ExportIsStableAcrossReopenAndRunsListInOrder) {
  std::string first;
  {
    auto store = open();
    ASSERT_TRUE(store);
    for (int r = 0; r < 3; ++r) {
      auto run = store->begin_run(RunStart{"run" + std::to_string(r), "cfg", "", make_header()});
      ASSERT_TRUE(run.ok());
      (void)write_run(*store, *run);
      ASSERT_TRUE(store->finish_run(*run, RunStatus::kFinished, std::nullopt, std::nullopt).ok());
    }
    std::ostringstream out;
    ASSERT_TRUE(store->export_trace(2, out).ok());
    first = out.str();
  }
  auto store = open();
  ASSERT_TRUE(store);
  std::ostringstream again;
  ASSERT_TRUE(store->export_trace(2, again).ok());
  EXPECT_EQ(again.str(), first);
  auto runs = store->list_runs();
  ASSERT_TRUE(runs.ok());
  ASSERT_EQ(runs->size(), 3U);
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ((*runs)[static_cast<std::size_t>(r)].id, r + 1);
    EXPECT_EQ((*runs)[static_cast<std::size_t>(r)].label, "run" + std::to_string(r));
    EXPECT_EQ((*runs)[static_cast<std::size_t>(r)].status, RunStatus::kFinished);
    EXPECT_FALSE((*runs)[static_cast<std::size_t>(r)].estimate_json.has_value());
  }
  std::ostringstream none;
  auto missing = store->export_trace(42, none);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "no such run");
  EXPECT_FALSE(store->get_run(42).ok());
}

TEST_F(StoreTest, LinesAreKeptAsGivenAndBadLinesAreRejectedAndCounted) {
  auto store = open();
  ASSERT_TRUE(store);
  estimation::TraceHeader h;
  h.created = "2026-12-13T10:00:00Z";
  auto run = store->begin_run(RunStart{std::nullopt, "cfg", "", h});
  ASSERT_TRUE(run.ok());
  const std::string sample =
      R"({"t":0.5,"phase":"contact","step":0,"width":0.05,"f1":[0,0,0,0,0,0],"f2":[0,0,0,0,0,0],"x":1})";
  const std::string event = R"({"t":0.6,"event":"contact","width":0.049})";
  EXPECT_TRUE(store->append_line(*run, sample));
  EXPECT_TRUE(store->append_line(*run, "not json"));
  EXPECT_TRUE(store->append_line(*run, R"({"phase":"contact"})"));  // no t
  EXPECT_TRUE(store->append_line(*run, R"([1,2,3])"));
  EXPECT_TRUE(store->append_line(*run, event + "\n"));
  EXPECT_TRUE(store->append_line(*run + 100, sample));  // no such run
  ASSERT_TRUE(store->flush().ok());
  const StoreStats st = store->stats();
  EXPECT_EQ(st.appended, 6U);
  EXPECT_EQ(st.written, 2U);
  EXPECT_EQ(st.rejected, 4U);

  std::ostringstream out;
  ASSERT_TRUE(store->export_trace(*run, out).ok());
  EXPECT_EQ(
      out.str(),
      R"({"created":"2026-12-13T10:00:00Z","d_offset":0.0,"format":"palpa-trace","version":1})"
      "\n" +
          sample + "\n" + event + "\n");
  auto info = store->get_run(*run);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->samples, 1);
  EXPECT_EQ(info->events, 1);
  EXPECT_FALSE(info->label.has_value());
  EXPECT_EQ(query("SELECT kind FROM events"), "contact");
}

TEST_F(StoreTest, RowsAfterTheRunFinishedAreRejectedAndFinishingTwiceFails) {
  auto store = open();
  ASSERT_TRUE(store);
  auto run = store->begin_run(RunStart{"x", "cfg", "", make_header()});
  ASSERT_TRUE(run.ok());
  EXPECT_TRUE(store->append_sample(*run, make_sample(0)));
  ASSERT_TRUE(store->finish_run(*run, RunStatus::kFinished, std::nullopt, std::nullopt).ok());
  EXPECT_TRUE(store->append_sample(*run, make_sample(1)));
  ASSERT_TRUE(store->flush().ok());
  EXPECT_EQ(store->stats().rejected, 1U);
  auto again = store->finish_run(*run, RunStatus::kAborted, "late", std::nullopt);
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().message, "run 1 is not running");
  EXPECT_FALSE(store->finish_run(*run, RunStatus::kRunning, std::nullopt, std::nullopt).ok());
  EXPECT_EQ(store->get_run(*run)->status, RunStatus::kFinished);
  EXPECT_EQ(store->get_run(*run)->samples, 1);
}

TEST_F(StoreTest, AFullQueueIsCountedNeverWaitedFor) {
  StoreOptions options;
  options.queue_capacity = 4;
  options.batch_period = std::chrono::seconds(30);  // the writer drains only when asked
  auto store = open(options);
  ASSERT_TRUE(store);
  auto run = store->begin_run(RunStart{"burst", "cfg", "", make_header()});
  ASSERT_TRUE(run.ok());
  int accepted = 0;
  for (int i = 0; i < 200; ++i) {
    accepted += store->append_sample(*run, make_sample(i)) ? 1 : 0;
  }
  ASSERT_TRUE(store->flush().ok());
  const StoreStats st = store->stats();
  EXPECT_EQ(st.appended, static_cast<std::uint64_t>(accepted));
  EXPECT_EQ(st.appended + st.dropped_queue_full, 200U);
  EXPECT_GT(st.dropped_queue_full, 0U);
  EXPECT_EQ(st.written, st.appended);
  EXPECT_EQ(store->get_run(*run)->samples, accepted);
}

TEST_F(StoreTest, AFreshDatabaseIsMigratedToTheCurrentSchemaInWalMode) {
  {
    auto store = open();
    ASSERT_TRUE(store);
  }
  EXPECT_EQ(query("PRAGMA user_version"), std::to_string(kSchemaVersion));
  EXPECT_EQ(query("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(query("SELECT COUNT(*) FROM sqlite_master WHERE type='table'"), "5");
  EXPECT_EQ(query("PRAGMA integrity_check"), "ok");
  auto store = open();  // reopening an up-to-date database changes nothing
  ASSERT_TRUE(store);
}

TEST_F(StoreTest, ANewerSchemaIsRefusedAndLeftUntouched) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(db_.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE future (x); PRAGMA user_version=99;", nullptr, nullptr,
                         nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  auto store = Store::open(db_);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.error().message.find("schema version 99 is newer than this program knows (" +
                                       std::to_string(kSchemaVersion) + ")"),
            std::string::npos)
      << store.error().message;
  EXPECT_EQ(query("PRAGMA user_version"), "99");
  EXPECT_EQ(query("PRAGMA journal_mode"), "delete");
  EXPECT_EQ(query("SELECT group_concat(name) FROM sqlite_master"), "future");
}

TEST_F(StoreTest, ANonDatabaseFileIsAClearError) {
  {
    std::ofstream f(db_);
    f << "this is not an SQLite database, it is long enough to have a header of sorts........";
  }
  auto store = Store::open(db_);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.error().message.find(db_.string()), std::string::npos);
}

TEST_F(StoreTest, RunsLeftRunningAreMarkedInterruptedAtTheNextOpen) {
  std::int64_t id = 0;
  {
    auto store = open();
    ASSERT_TRUE(store);
    auto done = store->begin_run(RunStart{"done", "cfg", "", make_header()});
    ASSERT_TRUE(done.ok());
    ASSERT_TRUE(store->finish_run(*done, RunStatus::kFinished, std::nullopt, "{}").ok());
    auto run = store->begin_run(RunStart{"left running", "cfg", "", make_header()});
    ASSERT_TRUE(run.ok());
    id = *run;
    (void)write_run(*store, id);
    ASSERT_TRUE(store->flush().ok());
    EXPECT_EQ(store->get_run(id)->status, RunStatus::kRunning);
    // While the writer has it open, marking leaves it alone.
    auto marked = store->mark_interrupted_runs();
    ASSERT_TRUE(marked.ok());
    EXPECT_EQ(*marked, 0);
  }  // closed without finishing the run, as a stopped daemon would
  auto store = open();
  ASSERT_TRUE(store);
  auto info = store->get_run(id);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->status, RunStatus::kInterrupted);
  EXPECT_EQ(info->reason, kInterruptedReason);
  EXPECT_EQ(info->samples, 30);
  EXPECT_EQ(store->get_run(1)->status, RunStatus::kFinished);
  EXPECT_EQ(store->get_run(1)->reason, std::nullopt);
}

// Schema 1 exactly as palpa 0.x created it (the first migration), with one finished run.
void make_schema_one_database(const fs::path& db_path) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(db_path.c_str(), &db), SQLITE_OK);
  const char* sql = R"sql(
PRAGMA journal_mode=WAL;
CREATE TABLE runs (
  id            INTEGER PRIMARY KEY,
  label         TEXT,
  started       TEXT NOT NULL,
  ended         TEXT,
  status        TEXT NOT NULL CHECK (status IN ('running', 'finished', 'aborted', 'interrupted')),
  reason        TEXT,
  configuration TEXT NOT NULL,
  capture_path  TEXT NOT NULL,
  trace_header  TEXT NOT NULL
);
CREATE INDEX runs_by_status ON runs (status);
CREATE TABLE samples (
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  seq    INTEGER NOT NULL,
  t      REAL NOT NULL,
  line   TEXT NOT NULL,
  PRIMARY KEY (run_id, seq)
) WITHOUT ROWID;
CREATE TABLE events (
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  seq    INTEGER NOT NULL,
  t      REAL NOT NULL,
  kind   TEXT NOT NULL,
  line   TEXT NOT NULL,
  PRIMARY KEY (run_id, seq)
) WITHOUT ROWID;
CREATE TABLE estimates (
  id      INTEGER PRIMARY KEY,
  run_id  INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  created TEXT NOT NULL,
  json    TEXT NOT NULL
);
CREATE INDEX estimates_by_run ON estimates (run_id);
INSERT INTO runs VALUES (1, 'balea', '2026-12-01T10:00:00.000Z', '2026-12-01T10:02:00.000Z',
  'finished', NULL, 'cfg', '', '{"format":"palpa-trace","version":1}');
INSERT INTO estimates VALUES (1, 1, '2026-12-01T10:02:00.000Z', '{"mass":{"value":0.3,"std":0.001}}');
PRAGMA user_version=1;
)sql";
  char* error = nullptr;
  ASSERT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, &error), SQLITE_OK) << (error ? error : "");
  sqlite3_close(db);
}

TEST_F(StoreTest, ASchemaOneDatabaseIsMigratedAndKeepsItsRuns) {
  make_schema_one_database(db_);
  auto store = open();
  ASSERT_TRUE(store);
  EXPECT_EQ(query("PRAGMA user_version"), std::to_string(kSchemaVersion));
  EXPECT_EQ(query("PRAGMA integrity_check"), "ok");
  auto old = store->get_run(1);
  ASSERT_TRUE(old.ok()) << old.error().message;
  EXPECT_EQ(old->label, "balea");
  EXPECT_EQ(old->status, RunStatus::kFinished);
  EXPECT_EQ(old->estimate_json, R"({"mass":{"value":0.3,"std":0.001}})");
  EXPECT_EQ(old->recognition_json, std::nullopt);
  // The migrated file takes new runs with their recognition.
  auto run = store->begin_run(RunStart{"finish", "cfg", "", make_header()});
  ASSERT_TRUE(run.ok()) << run.error().message;
  ASSERT_TRUE(
      store->finish_run(*run, RunStatus::kFinished, std::nullopt, "{}", R"({"label":"finish"})")
          .ok());
  EXPECT_EQ(store->get_run(*run)->recognition_json, R"({"label":"finish"})");
}

TEST_F(StoreTest, TheRecognitionIsKeptWithTheLatestEstimate) {
  auto store = open();
  ASSERT_TRUE(store);
  auto run = store->begin_run(RunStart{"balea", "cfg", "", make_header()});
  ASSERT_TRUE(run.ok());
  const std::string recognition =
      R"({"trace":"run 1","label":"balea","probability":1.0,"unknown":false})";
  ASSERT_TRUE(
      store->finish_run(*run, RunStatus::kFinished, std::nullopt, R"({"mass":null})", recognition)
          .ok());
  auto info = store->get_run(*run);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->recognition_json, recognition);
  EXPECT_EQ(query("SELECT recognition FROM estimates WHERE run_id = " + std::to_string(*run)),
            recognition);
  auto listed = store->list_runs();
  ASSERT_TRUE(listed.ok());
  ASSERT_EQ(listed->size(), 1U);
  EXPECT_EQ(listed->front().recognition_json, recognition);

  // Without an estimate there is nothing to keep a recognition with; without a model it is null.
  auto bare = store->begin_run(RunStart{"x", "cfg", "", make_header()});
  ASSERT_TRUE(bare.ok());
  ASSERT_TRUE(
      store->finish_run(*bare, RunStatus::kAborted, "stop", std::nullopt, recognition).ok());
  EXPECT_EQ(store->get_run(*bare)->recognition_json, std::nullopt);
  auto no_model = store->begin_run(RunStart{"y", "cfg", "", make_header()});
  ASSERT_TRUE(no_model.ok());
  ASSERT_TRUE(store->finish_run(*no_model, RunStatus::kFinished, std::nullopt, "{}").ok());
  EXPECT_EQ(store->get_run(*no_model)->recognition_json, std::nullopt);
}

TEST_F(StoreTest, AReaderReadsALiveStoreWithoutWritingToIt) {
  auto store = open();
  ASSERT_TRUE(store);
  auto run = store->begin_run(RunStart{"balea", "cfg", "", make_header()});
  ASSERT_TRUE(run.ok());
  ASSERT_TRUE(store
                  ->finish_run(*run, RunStatus::kFinished, std::nullopt, R"({"mass":null})",
                               R"({"label":"balea"})")
                  .ok());
  auto running = store->begin_run(RunStart{"box_1", "cfg", "", make_header()});
  ASSERT_TRUE(running.ok());

  auto reader = StoreReader::open(db_);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  EXPECT_EQ((*reader)->schema_version(), kSchemaVersion);
  auto runs = (*reader)->list_runs();
  ASSERT_TRUE(runs.ok()) << runs.error().message;
  ASSERT_EQ(runs->size(), 2U);
  EXPECT_EQ((*runs)[0].label, "balea");
  EXPECT_EQ((*runs)[0].estimate_json, R"({"mass":null})");
  EXPECT_EQ((*runs)[0].recognition_json, R"({"label":"balea"})");
  // A reader never marks a live daemon's run interrupted.
  EXPECT_EQ((*runs)[1].status, RunStatus::kRunning);
  EXPECT_EQ((*reader)->get_run(*running)->label, "box_1");
  EXPECT_FALSE((*reader)->get_run(99).ok());
  // It sees what the writer commits after it opened.
  ASSERT_TRUE(store->finish_run(*running, RunStatus::kFinished, std::nullopt, "{}").ok());
  EXPECT_EQ((*reader)->get_run(*running)->status, RunStatus::kFinished);
}

TEST_F(StoreTest, AReaderReadsASchemaOneFileAsItIs) {
  make_schema_one_database(db_);
  auto reader = StoreReader::open(db_);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  EXPECT_EQ((*reader)->schema_version(), 1);
  auto runs = (*reader)->list_runs();
  ASSERT_TRUE(runs.ok()) << runs.error().message;
  ASSERT_EQ(runs->size(), 1U);
  EXPECT_EQ((*runs)[0].label, "balea");
  EXPECT_EQ((*runs)[0].recognition_json, std::nullopt);
  reader->reset();
  EXPECT_EQ(query("PRAGMA user_version"), "1");  // not migrated
}

TEST_F(StoreTest, AReaderRefusesWhatIsNotAStoreItKnows) {
  auto missing = StoreReader::open(dir_ / "nothing.db");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("no such file"), std::string::npos)
      << missing.error().message;
  EXPECT_FALSE(fs::exists(dir_ / "nothing.db"));

  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(db_.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE other (x);", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  auto empty = StoreReader::open(db_);
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.error().message.find("not a palpa store"), std::string::npos)
      << empty.error().message;

  ASSERT_EQ(query("PRAGMA user_version=7"), "");
  auto newer = StoreReader::open(db_);
  ASSERT_FALSE(newer.ok());
  EXPECT_NE(newer.error().message.find("schema version 7 is newer"), std::string::npos)
      << newer.error().message;

  {
    std::ofstream f(dir_ / "garbage.db");
    f << "this is not an SQLite database, it is long enough to have a header of sorts........";
  }
  auto garbage = StoreReader::open(dir_ / "garbage.db");
  ASSERT_FALSE(garbage.ok());
  EXPECT_NE(garbage.error().message.find("garbage.db"), std::string::npos)
      << garbage.error().message;
}

PadCalibration make_calibration(std::int64_t run_id, double k, bool valid) {
  PadCalibration c;
  c.run_id = run_id;
  c.pad.model = "quadratic";
  c.pad.k = k;
  c.pad.n = 2.0;
  c.pad.std = 0.004 * k;
  c.contact_width = 0.0501;
  c.chi2_per_dof = 1.1;
  c.valid = valid;
  if (!valid) {
    c.reason = "not rigid";
  }
  return c;
}

TEST_F(StoreTest, APadCalibrationIsStoredWithItsDateAndRunAndReadsBackExactly) {
  auto store = open();
  ASSERT_TRUE(store);
  auto none = store->latest_pad_calibration();
  ASSERT_TRUE(none.ok()) << none.error().message;
  EXPECT_FALSE(none->has_value());
  auto run = store->begin_run(RunStart{"calibration", "cfg", "", make_header()});
  ASSERT_TRUE(run.ok());
  PadCalibration c = make_calibration(*run, 6.2e6 + 1.0 / 3.0, true);
  c.pad.model = "power";
  c.pad.n = 1.9;
  c.pad.n_std = 0.01;
  auto stored = store->add_pad_calibration(c);
  ASSERT_TRUE(stored.ok()) << stored.error().message;
  EXPECT_GT(stored->id, 0);
  EXPECT_EQ(stored->created.size(), std::string("2026-12-13T10:00:00.123Z").size());
  auto latest = store->latest_pad_calibration();
  ASSERT_TRUE(latest.ok() && latest->has_value());
  const PadCalibration& l = **latest;
  EXPECT_EQ(l.id, stored->id);
  EXPECT_EQ(l.created, stored->created);
  EXPECT_EQ(l.run_id, *run);
  EXPECT_EQ(l.pad.model, "power");
  EXPECT_EQ(l.pad.k, c.pad.k);  // bit for bit
  EXPECT_EQ(l.pad.std, c.pad.std);
  EXPECT_EQ(l.pad.n, 1.9);
  EXPECT_EQ(l.pad.n_std, 0.01);
  EXPECT_EQ(l.contact_width, 0.0501);
  EXPECT_EQ(l.chi2_per_dof, 1.1);
  EXPECT_TRUE(l.valid);
  EXPECT_EQ(l.reason, std::nullopt);
}

TEST_F(StoreTest, TheNewestValidPadCalibrationWinsAndSurvivesReopen) {
  {
    auto store = open();
    ASSERT_TRUE(store);
    for (int i = 0; i < 3; ++i) {
      auto run = store->begin_run(RunStart{"calibration", "cfg", "", make_header()});
      ASSERT_TRUE(run.ok());
      ASSERT_TRUE(store->finish_run(*run, RunStatus::kFinished, std::nullopt, "{}").ok());
    }
    ASSERT_TRUE(store->add_pad_calibration(make_calibration(1, 5.0e6, true)).ok());
    ASSERT_TRUE(store->add_pad_calibration(make_calibration(2, 6.0e6, true)).ok());
    // Newer, but not valid: kept for the record, never used.
    ASSERT_TRUE(store->add_pad_calibration(make_calibration(3, 1.0e5, false)).ok());
    auto latest = store->latest_pad_calibration();
    ASSERT_TRUE(latest.ok() && latest->has_value());
    EXPECT_EQ((*latest)->pad.k, 6.0e6);
  }
  auto store = open();
  ASSERT_TRUE(store);
  auto latest = store->latest_pad_calibration();
  ASSERT_TRUE(latest.ok() && latest->has_value());
  EXPECT_EQ((*latest)->pad.k, 6.0e6);
  EXPECT_EQ((*latest)->run_id, 2);
  auto all = store->list_pad_calibrations();
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 3U);
  EXPECT_FALSE((*all)[2].valid);
  EXPECT_EQ((*all)[2].reason, "not rigid");
  EXPECT_LT((*all)[0].id, (*all)[1].id);
}

TEST_F(StoreTest, ABadPadCalibrationIsRefusedBeforeTheDatabase) {
  auto store = open();
  ASSERT_TRUE(store);
  PadCalibration c = make_calibration(1, 5e6, true);
  c.pad.k = -1.0;
  EXPECT_FALSE(store->add_pad_calibration(c).ok());
  c = make_calibration(1, 5e6, true);
  c.pad.model = "cubic";
  EXPECT_FALSE(store->add_pad_calibration(c).ok());
  EXPECT_FALSE(store->latest_pad_calibration()->has_value());
  // The run it came from must be a stored run (a foreign key).
  EXPECT_FALSE(store->add_pad_calibration(make_calibration(42, 5e6, true)).ok());
}

TEST_F(StoreTest, ASchemaTwoDatabaseOpensWithoutPadCalibrationsAndTakesOne) {
  // Schema 2 as a release before pad calibrations wrote it: schema 1 and its migration.
  make_schema_one_database(db_);
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(db_.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db,
                           "ALTER TABLE estimates ADD COLUMN recognition TEXT; "
                           "PRAGMA user_version=2;",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  {
    auto reader = StoreReader::open(db_);  // the reader does not migrate
    ASSERT_TRUE(reader.ok()) << reader.error().message;
    EXPECT_EQ((*reader)->schema_version(), 2);
  }
  auto store = open();
  ASSERT_TRUE(store);
  EXPECT_EQ(query("PRAGMA user_version"), "3");
  EXPECT_EQ(query("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(store->get_run(1)->label, "balea");
  auto none = store->latest_pad_calibration();
  ASSERT_TRUE(none.ok()) << none.error().message;
  EXPECT_FALSE(none->has_value());
  ASSERT_TRUE(store->add_pad_calibration(make_calibration(1, 5.5e6, true)).ok());
  EXPECT_EQ((*store->latest_pad_calibration())->run_id, 1);
}

}  // namespace
}  // namespace palpa::store
