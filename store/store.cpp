#include "store/store.hpp"

#include <sqlite3.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <ctime>
#include <future>
#include <map>
#include <mutex>
#include <ostream>
#include <sstream>
#include <thread>
#include <utility>

#include "palpa/bounded_queue.hpp"
#include "palpa/leave_realtime.hpp"

namespace palpa::store {
namespace {

// Migration i takes the schema from version i to i + 1; they run in order at open, each in its own
// transaction together with the new user_version. Never edit a released one: append a new one.
constexpr const char* kMigrations[] = {
    R"sql(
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
-- Samples and events share one sequence per run: it is the order of the exported trace.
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
)sql",
    // 2: the recognition palpad made from an estimate (null: no model, or a run before schema 2).
    R"sql(
ALTER TABLE estimates ADD COLUMN recognition TEXT;
)sql",
    // 3: the pad calibrations (issue 17): a store of schema 2 opens with none.
    R"sql(
CREATE TABLE pad_calibrations (
  id            INTEGER PRIMARY KEY,
  created       TEXT NOT NULL,
  run_id        INTEGER REFERENCES runs (id) ON DELETE SET NULL,
  model         TEXT NOT NULL CHECK (model IN ('quadratic', 'power')),
  k             REAL NOT NULL CHECK (k > 0),
  k_std         REAL,
  n             REAL NOT NULL CHECK (n > 0),
  n_std         REAL,
  contact_width REAL,
  chi2_per_dof  REAL,
  valid         INTEGER NOT NULL CHECK (valid IN (0, 1)),
  reason        TEXT
);
CREATE INDEX pad_calibrations_valid ON pad_calibrations (valid, id);
)sql",
};
static_assert(std::size(kMigrations) == kSchemaVersion);

std::string now_iso8601() {
  const auto now = std::chrono::system_clock::now();
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t secs = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms % 1000));
  return out;
}

std::string sqlite_error(sqlite3* db, std::string_view what) {
  return std::string(what) + ": " + (db != nullptr ? sqlite3_errmsg(db) : "out of memory");
}

Status exec(sqlite3* db, const char* sql) {
  char* message = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &message) != SQLITE_OK) {
    std::string text = message != nullptr ? message : sqlite3_errmsg(db);
    sqlite3_free(message);
    return fail(text);
  }
  return {};
}

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
using Db = std::unique_ptr<sqlite3, DbCloser>;

struct StmtFinalizer {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Stmt = std::unique_ptr<sqlite3_stmt, StmtFinalizer>;

Result<Stmt> prepare(sqlite3* db, const char* sql) {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v3(db, sql, -1, SQLITE_PREPARE_PERSISTENT, &s, nullptr) != SQLITE_OK) {
    return fail(sqlite_error(db, std::string("prepare ") + sql));
  }
  return Stmt(s);
}

void bind_text(sqlite3_stmt* s, int i, std::string_view text) {
  sqlite3_bind_text(s, i, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
}
void bind_optional(sqlite3_stmt* s, int i, const std::optional<std::string>& text) {
  if (text) {
    bind_text(s, i, *text);
  } else {
    sqlite3_bind_null(s, i);
  }
}
void bind_optional_double(sqlite3_stmt* s, int i, const std::optional<double>& value) {
  if (value) {
    sqlite3_bind_double(s, i, *value);
  } else {
    sqlite3_bind_null(s, i);
  }
}
void bind_optional_int(sqlite3_stmt* s, int i, const std::optional<std::int64_t>& value) {
  if (value) {
    sqlite3_bind_int64(s, i, *value);
  } else {
    sqlite3_bind_null(s, i);
  }
}
std::string column_text(sqlite3_stmt* s, int i) {
  const auto* p = sqlite3_column_text(s, i);
  return p == nullptr ? std::string()
                      : std::string(reinterpret_cast<const char*>(p),
                                    static_cast<std::size_t>(sqlite3_column_bytes(s, i)));
}
std::optional<std::string> column_optional(sqlite3_stmt* s, int i) {
  if (sqlite3_column_type(s, i) == SQLITE_NULL) {
    return std::nullopt;
  }
  return column_text(s, i);
}

Result<Db> open_connection(const std::filesystem::path& path, const StoreOptions& options) {
  sqlite3* raw = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &raw,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  Db db(raw);
  if (rc != SQLITE_OK) {
    return fail(sqlite_error(raw, "open " + path.string()));
  }
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, static_cast<int>(options.busy_timeout.count()));
  return db;
}

Result<int> user_version(sqlite3* db) {
  auto s = prepare(db, "PRAGMA user_version");
  if (!s) {
    return fail(s.error());
  }
  if (sqlite3_step(s->get()) != SQLITE_ROW) {
    return fail(sqlite_error(db, "read user_version"));
  }
  return sqlite3_column_int(s->get(), 0);
}

// Set on every connection: the journal mode is a property of the file, the others of the
// connection. synchronous=NORMAL: in WAL mode a committed batch survives a crash or kill -9 of the
// daemon (it is in the WAL, i.e. handed to the kernel), and a power cut can lose only the latest
// batches, never the database's consistency; the commits that end or begin a run switch to FULL
// (an fsync of the WAL) so a finished run survives a power cut as well. FULL for every 50 ms batch
// would fsync 20 times a second for data the next batch makes stale anyway.
Status configure(sqlite3* db) {
  auto s = prepare(db, "PRAGMA journal_mode=WAL");
  if (!s) {
    return fail(s.error());
  }
  if (sqlite3_step(s->get()) != SQLITE_ROW || column_text(s->get(), 0) != "wal") {
    return fail(sqlite_error(db, "cannot switch the database to WAL mode"));
  }
  if (auto st = exec(db, "PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON;"); !st) {
    return st;
  }
  return {};
}

Status migrate(sqlite3* db, int from) {
  for (int v = from; v < kSchemaVersion; ++v) {
    if (auto st = exec(db, "BEGIN IMMEDIATE"); !st) {
      return fail("migration to schema " + std::to_string(v + 1) + ": " + st.error().message);
    }
    auto st = exec(db, kMigrations[v]);
    if (st) {
      st = exec(db, ("PRAGMA user_version=" + std::to_string(v + 1)).c_str());
    }
    if (st) {
      st = exec(db, "COMMIT");
    }
    if (!st) {
      (void)exec(db, "ROLLBACK");
      return fail("migration to schema " + std::to_string(v + 1) + ": " + st.error().message);
    }
  }
  return {};
}

Result<int> mark_running_interrupted(sqlite3* db, const std::vector<std::int64_t>& keep) {
  std::string sql = "UPDATE runs SET status='interrupted', reason=?1 WHERE status='running'";
  for (std::size_t i = 0; i < keep.size(); ++i) {
    sql += (i == 0 ? " AND id NOT IN (" : ",") + std::to_string(keep[i]);
  }
  if (!keep.empty()) {
    sql += ")";
  }
  auto s = prepare(db, sql.c_str());
  if (!s) {
    return fail(s.error());
  }
  bind_text(s->get(), 1, kInterruptedReason);
  if (sqlite3_step(s->get()) != SQLITE_DONE) {
    return fail(sqlite_error(db, "mark interrupted runs"));
  }
  return sqlite3_changes(db);
}

// One line of palpa-trace v1 for a sample or an event, formatted by the trace writer itself so the
// store's export never drifts from estimation::write_trace: a one-record trace, its header dropped.
std::optional<std::string> trace_line(const estimation::Trace& one) {
  std::ostringstream out;
  if (!estimation::write_trace(out, one)) {
    return std::nullopt;
  }
  std::string text = out.str();
  const auto first = text.find('\n');
  if (first == std::string::npos || text.size() < first + 2) {
    return std::nullopt;
  }
  return text.substr(first + 1, text.size() - first - 2);
}

std::string header_line(const estimation::TraceHeader& header) {
  std::ostringstream out;
  (void)estimation::write_trace(out, estimation::Trace{header, {}, {}});
  std::string text = out.str();
  if (!text.empty() && text.back() == '\n') {
    text.pop_back();
  }
  return text;
}

// What the writer thread is asked to do and cannot be dropped: the caller waits for the answer.
struct Request {
  enum class Op { kBegin, kFinish, kFlush, kMarkInterrupted, kPadCalibration } op = Op::kFlush;
  const RunStart* start = nullptr;
  PadCalibration* calibration = nullptr;  // kPadCalibration: filled with its id and date
  std::int64_t run_id = 0;
  RunStatus status = RunStatus::kFinished;
  std::optional<std::string> reason;
  std::optional<std::string> estimate_json;
  std::optional<std::string> recognition_json;
  std::promise<Result<std::int64_t>> done;
};

struct EventFields {
  double t = 0.0;
  estimation::EventKind kind = estimation::EventKind::kPhaseStart;
  std::optional<estimation::Phase> phase;
  std::optional<int> step;
  std::optional<double> width;
  bool has_reason = false;
  std::uint8_t reason_size = 0;
  char reason[Store::kMaxReasonBytes] = {};
};

struct Item {
  enum class Kind : std::uint8_t { kSample, kEvent, kLine, kRequest } kind = Kind::kSample;
  std::int64_t run_id = 0;
  estimation::Sample sample;
  EventFields event;
  std::string line;
  Request* request = nullptr;
};

}  // namespace

struct Store::Impl {
  explicit Impl(StoreOptions o) : options(o), queue(o.queue_capacity) {}

  StoreOptions options;
  std::filesystem::path path;
  Db writer_db;
  Db reader_db;
  std::mutex reader_mutex;
  BoundedQueue<Item> queue;

  std::thread writer;
  std::mutex wake_mutex;
  std::condition_variable wake;
  bool wake_requested = false;  // under wake_mutex
  bool stopping = false;        // under wake_mutex

  std::atomic<std::uint64_t> appended{0}, written{0}, dropped{0}, rejected{0}, lost{0},
      write_errors{0}, batches{0};

  // Writer thread only.
  std::map<std::int64_t, std::int64_t> open_runs;  // run id → next sequence number
  Stmt insert_run, insert_sample, insert_event, update_run, insert_estimate, insert_calibration;

  Status prepare_statements() {
    sqlite3* db = writer_db.get();
    struct {
      Stmt* target;
      const char* sql;
    } all[] = {
        {&insert_run,
         "INSERT INTO runs (label, started, status, configuration, capture_path, trace_header) "
         "VALUES (?1, ?2, 'running', ?3, ?4, ?5)"},
        {&insert_sample, "INSERT INTO samples (run_id, seq, t, line) VALUES (?1, ?2, ?3, ?4)"},
        {&insert_event,
         "INSERT INTO events (run_id, seq, t, kind, line) VALUES (?1, ?2, ?3, ?4, ?5)"},
        {&update_run,
         "UPDATE runs SET status=?2, reason=?3, ended=?4 WHERE id=?1 AND status='running'"},
        {&insert_estimate,
         "INSERT INTO estimates (run_id, created, json, recognition) VALUES (?1, ?2, ?3, ?4)"},
        {&insert_calibration,
         "INSERT INTO pad_calibrations (created, run_id, model, k, k_std, n, n_std, "
         "contact_width, chi2_per_dof, valid, reason) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)"},
    };
    for (auto& [target, sql] : all) {
      auto s = prepare(db, sql);
      if (!s) {
        return fail(s.error());
      }
      *target = std::move(*s);
    }
    return {};
  }

  void notify() {
    {
      std::lock_guard lock(wake_mutex);
      wake_requested = true;
    }
    wake.notify_one();
  }

  // Off the cycle path: waits for room rather than dropping, since the caller waits for the answer.
  Result<std::int64_t> submit(Request& request) {
    auto answer = request.done.get_future();
    while (!queue.try_push([&](Item& item) {
      item.kind = Item::Kind::kRequest;
      item.request = &request;
    })) {
      notify();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    notify();
    return answer.get();
  }

  void run_writer() {
    std::vector<Item> batch;
    batch.reserve(options.batch_rows);
    for (;;) {
      bool stop = false;
      {
        std::unique_lock lock(wake_mutex);
        wake.wait_for(lock, options.batch_period, [&] { return wake_requested || stopping; });
        wake_requested = false;
        stop = stopping;
      }
      drain(batch);
      if (stop) {
        drain(batch);
        return;
      }
    }
  }

  void drain(std::vector<Item>& batch) {
    for (;;) {
      batch.clear();
      while (batch.size() < options.batch_rows && queue.try_pop([&](Item& item) {
        batch.push_back(std::move(item));
        item = Item{};  // the slot is left empty, not in a moved-from state
      })) {
      }
      if (batch.empty()) {
        return;
      }
      commit(batch);
    }
  }

  // One transaction for the batch; the requests in it are answered after the commit.
  void commit(std::vector<Item>& batch) {
    sqlite3* db = writer_db.get();
    const bool durable = std::any_of(batch.begin(), batch.end(), [](const Item& i) {
      return i.kind == Item::Kind::kRequest && i.request->op != Request::Op::kFlush;
    });
    if (durable) {
      (void)exec(db, "PRAGMA synchronous=FULL");
    }
    const auto saved_runs = open_runs;
    std::vector<std::pair<Request*, Result<std::int64_t>>> answers;
    std::uint64_t rows = 0;
    std::uint64_t bad = 0;
    Status st = exec(db, "BEGIN IMMEDIATE");
    for (Item& item : batch) {
      if (!st) {
        break;
      }
      if (item.kind == Item::Kind::kRequest) {
        answers.emplace_back(item.request, handle(*item.request, st));
        continue;
      }
      const auto run = open_runs.find(item.run_id);
      std::optional<std::string> line;
      std::string kind;
      double t = 0.0;
      if (run != open_runs.end()) {
        line = format(item, kind, t);
      }
      if (!line) {
        ++bad;
        continue;
      }
      sqlite3_stmt* s = kind.empty() ? insert_sample.get() : insert_event.get();
      sqlite3_reset(s);
      sqlite3_bind_int64(s, 1, item.run_id);
      sqlite3_bind_int64(s, 2, run->second++);
      sqlite3_bind_double(s, 3, t);
      if (kind.empty()) {
        bind_text(s, 4, *line);
      } else {
        bind_text(s, 4, kind);
        bind_text(s, 5, *line);
      }
      if (sqlite3_step(s) != SQLITE_DONE) {
        st = fail(sqlite_error(db, "insert row"));
        break;
      }
      ++rows;
    }
    if (st) {
      st = exec(db, "COMMIT");
    }
    if (durable) {
      (void)exec(db, "PRAGMA synchronous=NORMAL");
    }
    rejected += bad;
    if (st) {
      written += rows;
      ++batches;
      for (auto& [request, answer] : answers) {
        request->done.set_value(std::move(answer));
      }
      // Answers for requests after a failure point are handled below; none here.
      return;
    }
    (void)exec(db, "ROLLBACK");
    open_runs = saved_runs;
    ++write_errors;
    std::uint64_t batch_rows = 0;
    for (const Item& item : batch) {
      if (item.kind != Item::Kind::kRequest) {
        ++batch_rows;
      }
    }
    lost += batch_rows - bad;
    const std::string message = "store: transaction failed: " + st.error().message;
    for (Item& item : batch) {
      if (item.kind == Item::Kind::kRequest) {
        item.request->done.set_value(fail(message));
      }
    }
  }

  std::optional<std::string> format(const Item& item, std::string& kind, double& t) {
    switch (item.kind) {
      case Item::Kind::kSample: {
        t = item.sample.t;
        return trace_line(estimation::Trace{{}, {item.sample}, {}});
      }
      case Item::Kind::kEvent: {
        const EventFields& f = item.event;
        estimation::Event e;
        e.t = f.t;
        e.kind = f.kind;
        e.phase = f.phase;
        e.step = f.step;
        e.width = f.width;
        if (f.has_reason) {
          e.reason = std::string(f.reason, f.reason_size);
        }
        if (!std::isfinite(e.t) || (e.width && !std::isfinite(*e.width))) {
          return std::nullopt;
        }
        t = e.t;
        kind = estimation::to_string(e.kind);
        return trace_line(estimation::Trace{{}, {}, {e}});
      }
      case Item::Kind::kLine: {
        const auto j = nlohmann::json::parse(item.line, nullptr, false);
        if (j.is_discarded() || !j.is_object()) {
          return std::nullopt;
        }
        const auto tj = j.find("t");
        if (tj == j.end() || !tj->is_number() || !std::isfinite(tj->get<double>())) {
          return std::nullopt;
        }
        t = tj->get<double>();
        if (const auto ev = j.find("event"); ev != j.end()) {
          if (!ev->is_string() || ev->get_ref<const std::string&>().empty()) {
            return std::nullopt;
          }
          kind = ev->get<std::string>();
        }
        // Kept as given (minus a trailing newline), so the export reproduces it byte for byte.
        std::string text = item.line;
        while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) {
          text.pop_back();
        }
        if (text.find('\n') != std::string::npos) {
          return std::nullopt;
        }
        return text;
      }
      case Item::Kind::kRequest:
        break;
    }
    return std::nullopt;
  }

  // Inside the batch's transaction; sets st on a database error.
  Result<std::int64_t> handle(Request& r, Status& st) {
    sqlite3* db = writer_db.get();
    switch (r.op) {
      case Request::Op::kFlush:
        return std::int64_t{0};
      case Request::Op::kMarkInterrupted: {
        std::vector<std::int64_t> keep;
        for (const auto& [id, seq] : open_runs) {
          keep.push_back(id);
        }
        auto n = mark_running_interrupted(db, keep);
        if (!n) {
          st = fail(n.error());
          return fail(n.error());
        }
        return std::int64_t{*n};
      }
      case Request::Op::kBegin: {
        const std::string started = now_iso8601();
        estimation::TraceHeader header = r.start->header;
        if (!header.created) {
          header.created = started;
        }
        sqlite3_stmt* s = insert_run.get();
        sqlite3_reset(s);
        bind_optional(s, 1, r.start->label);
        bind_text(s, 2, started);
        bind_text(s, 3, r.start->configuration);
        bind_text(s, 4, r.start->capture_path);
        bind_text(s, 5, header_line(header));
        if (sqlite3_step(s) != SQLITE_DONE) {
          st = fail(sqlite_error(db, "insert run"));
          return fail(st.error());
        }
        const std::int64_t id = sqlite3_last_insert_rowid(db);
        open_runs[id] = 0;
        return id;
      }
      case Request::Op::kPadCalibration: {
        PadCalibration& c = *r.calibration;
        c.created = now_iso8601();
        sqlite3_stmt* s = insert_calibration.get();
        sqlite3_reset(s);
        sqlite3_clear_bindings(s);
        bind_text(s, 1, c.created);
        bind_optional_int(s, 2, c.run_id);
        bind_text(s, 3, c.pad.model);
        sqlite3_bind_double(s, 4, c.pad.k);
        bind_optional_double(s, 5, c.pad.std);
        sqlite3_bind_double(s, 6, c.pad.n);
        bind_optional_double(s, 7, c.pad.n_std);
        bind_optional_double(s, 8, c.contact_width);
        bind_optional_double(s, 9, c.chi2_per_dof);
        sqlite3_bind_int(s, 10, c.valid ? 1 : 0);
        bind_optional(s, 11, c.reason);
        if (sqlite3_step(s) != SQLITE_DONE) {
          st = fail(sqlite_error(db, "insert pad calibration"));
          return fail(st.error());
        }
        c.id = sqlite3_last_insert_rowid(db);
        return c.id;
      }
      case Request::Op::kFinish: {
        if (open_runs.find(r.run_id) == open_runs.end()) {
          return fail("run " + std::to_string(r.run_id) + " is not running");
        }
        const std::string ended = now_iso8601();
        sqlite3_stmt* s = update_run.get();
        sqlite3_reset(s);
        sqlite3_bind_int64(s, 1, r.run_id);
        bind_text(s, 2, to_string(r.status));
        bind_optional(s, 3, r.reason);
        bind_text(s, 4, ended);
        if (sqlite3_step(s) != SQLITE_DONE) {
          st = fail(sqlite_error(db, "finish run"));
          return fail(st.error());
        }
        if (r.estimate_json) {
          s = insert_estimate.get();
          sqlite3_reset(s);
          sqlite3_bind_int64(s, 1, r.run_id);
          bind_text(s, 2, ended);
          bind_text(s, 3, *r.estimate_json);
          bind_optional(s, 4, r.recognition_json);
          if (sqlite3_step(s) != SQLITE_DONE) {
            st = fail(sqlite_error(db, "insert estimate"));
            return fail(st.error());
          }
        }
        open_runs.erase(r.run_id);
        return r.run_id;
      }
    }
    return std::int64_t{0};
  }
};

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::kRunning:
      return "running";
    case RunStatus::kFinished:
      return "finished";
    case RunStatus::kAborted:
      return "aborted";
    case RunStatus::kInterrupted:
      return "interrupted";
  }
  return "interrupted";
}

std::optional<RunStatus> run_status_from_string(std::string_view text) {
  for (RunStatus s :
       {RunStatus::kRunning, RunStatus::kFinished, RunStatus::kAborted, RunStatus::kInterrupted}) {
    if (text == to_string(s)) {
      return s;
    }
  }
  return std::nullopt;
}

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Store::~Store() {
  {
    std::lock_guard lock(impl_->wake_mutex);
    impl_->stopping = true;
  }
  impl_->wake.notify_one();
  if (impl_->writer.joinable()) {
    impl_->writer.join();
  }
}

Result<std::unique_ptr<Store>> Store::open(const std::filesystem::path& path,
                                           StoreOptions options) {
  if (options.queue_capacity == 0 || options.batch_rows == 0) {
    return fail("store: queue_capacity and batch_rows must be positive");
  }
  auto impl = std::make_unique<Impl>(options);
  impl->path = path;
  const std::string where = "store " + path.string() + ": ";
  auto db = open_connection(path, options);
  if (!db) {
    return fail(where + db.error().message);
  }
  // The version is checked before anything is written, so a newer database stays untouched.
  auto version = user_version(db->get());
  if (!version) {
    return fail(where + version.error().message);
  }
  if (*version > kSchemaVersion) {
    return fail(where + "schema version " + std::to_string(*version) +
                " is newer than this program knows (" + std::to_string(kSchemaVersion) +
                "); refusing to open it");
  }
  if (*version < 0) {
    return fail(where + "schema version " + std::to_string(*version) + " is not palpa's");
  }
  if (auto st = configure(db->get()); !st) {
    return fail(where + st.error().message);
  }
  if (auto st = migrate(db->get(), *version); !st) {
    return fail(where + st.error().message);
  }
  if (auto n = mark_running_interrupted(db->get(), {}); !n) {
    return fail(where + n.error().message);
  }
  impl->writer_db = std::move(*db);
  if (auto st = impl->prepare_statements(); !st) {
    return fail(where + st.error().message);
  }
  auto reader = open_connection(path, options);
  if (!reader) {
    return fail(where + reader.error().message);
  }
  if (auto st = configure(reader->get()); !st) {
    return fail(where + st.error().message);
  }
  impl->reader_db = std::move(*reader);
  Impl* raw = impl.get();
  impl->writer = std::thread([raw] {
    palpa::leave_realtime();
    raw->run_writer();
  });
  return std::unique_ptr<Store>(new Store(std::move(impl)));
}

Result<std::int64_t> Store::begin_run(const RunStart& start) {
  Request r;
  r.op = Request::Op::kBegin;
  r.start = &start;
  return impl_->submit(r);
}

bool Store::append_sample(std::int64_t run_id, const estimation::Sample& sample) noexcept {
  const bool ok = impl_->queue.try_push([&](Item& item) {
    item.kind = Item::Kind::kSample;
    item.run_id = run_id;
    item.sample = sample;
  });
  ++(ok ? impl_->appended : impl_->dropped);
  return ok;
}

bool Store::append_event(std::int64_t run_id, const estimation::Event& event) noexcept {
  const bool ok = impl_->queue.try_push([&](Item& item) {
    item.kind = Item::Kind::kEvent;
    item.run_id = run_id;
    EventFields& f = item.event;
    f.t = event.t;
    f.kind = event.kind;
    f.phase = event.phase;
    f.step = event.step;
    f.width = event.width;
    f.has_reason = event.reason.has_value();
    const std::size_t n = f.has_reason ? std::min(event.reason->size(), kMaxReasonBytes) : 0;
    if (n > 0) {
      std::memcpy(f.reason, event.reason->data(), n);
    }
    f.reason_size = static_cast<std::uint8_t>(n);
  });
  ++(ok ? impl_->appended : impl_->dropped);
  return ok;
}

bool Store::append_line(std::int64_t run_id, std::string line) {
  const bool ok = impl_->queue.try_push([&](Item& item) {
    item.kind = Item::Kind::kLine;
    item.run_id = run_id;
    item.line = std::move(line);
  });
  ++(ok ? impl_->appended : impl_->dropped);
  return ok;
}

Status Store::finish_run(std::int64_t run_id, RunStatus status, std::optional<std::string> reason,
                         std::optional<std::string> estimate_json,
                         std::optional<std::string> recognition_json) {
  if (status == RunStatus::kRunning) {
    return fail("finish_run: a run cannot finish as running");
  }
  Request r;
  r.op = Request::Op::kFinish;
  r.run_id = run_id;
  r.status = status;
  r.reason = std::move(reason);
  r.estimate_json = std::move(estimate_json);
  r.recognition_json = std::move(recognition_json);
  auto answer = impl_->submit(r);
  if (!answer) {
    return fail(answer.error());
  }
  return {};
}

Result<PadCalibration> Store::add_pad_calibration(PadCalibration calibration) {
  const auto& p = calibration.pad;
  if ((p.model != "quadratic" && p.model != "power") || !std::isfinite(p.k) || !(p.k > 0.0) ||
      !std::isfinite(p.n) || !(p.n > 0.0)) {
    return fail("pad calibration: the pad model must be quadratic or power with k > 0 and n > 0");
  }
  Request r;
  r.op = Request::Op::kPadCalibration;
  r.calibration = &calibration;
  auto answer = impl_->submit(r);
  if (!answer) {
    return fail(answer.error());
  }
  return calibration;
}

Status Store::flush() {
  Request r;
  r.op = Request::Op::kFlush;
  auto answer = impl_->submit(r);
  if (!answer) {
    return fail(answer.error());
  }
  return {};
}

Result<int> Store::mark_interrupted_runs() {
  Request r;
  r.op = Request::Op::kMarkInterrupted;
  auto answer = impl_->submit(r);
  if (!answer) {
    return fail(answer.error());
  }
  return static_cast<int>(*answer);
}

namespace {

// The run query for a database of schema `version` (a StoreReader may read an older one).
std::string run_columns(int version) {
  return std::string(
             "SELECT r.id, r.label, r.started, r.ended, r.status, r.reason, r.configuration, "
             "r.capture_path, "
             "(SELECT json FROM estimates e WHERE e.run_id = r.id ORDER BY e.id DESC LIMIT 1), "
             "(SELECT COUNT(*) FROM samples s WHERE s.run_id = r.id), "
             "(SELECT COUNT(*) FROM events v WHERE v.run_id = r.id), ") +
         (version >= 2 ? "(SELECT recognition FROM estimates e WHERE e.run_id = r.id ORDER BY e.id "
                         "DESC LIMIT 1)"
                       : "NULL") +
         " FROM runs r";
}

RunInfo run_from_row(sqlite3_stmt* s) {
  RunInfo r;
  r.id = sqlite3_column_int64(s, 0);
  r.label = column_optional(s, 1);
  r.started = column_text(s, 2);
  r.ended = column_optional(s, 3);
  r.status = run_status_from_string(column_text(s, 4)).value_or(RunStatus::kInterrupted);
  r.reason = column_optional(s, 5);
  r.configuration = column_text(s, 6);
  r.capture_path = column_text(s, 7);
  r.estimate_json = column_optional(s, 8);
  r.samples = sqlite3_column_int64(s, 9);
  r.events = sqlite3_column_int64(s, 10);
  r.recognition_json = column_optional(s, 11);
  return r;
}

Result<std::vector<RunInfo>> list_runs_on(sqlite3* db, int version) {
  auto s = prepare(db, (run_columns(version) + " ORDER BY r.id").c_str());
  if (!s) {
    return fail(s.error());
  }
  std::vector<RunInfo> runs;
  int rc = 0;
  while ((rc = sqlite3_step(s->get())) == SQLITE_ROW) {
    runs.push_back(run_from_row(s->get()));
  }
  if (rc != SQLITE_DONE) {
    return fail(sqlite_error(db, "list runs"));
  }
  return runs;
}

Result<RunInfo> get_run_on(sqlite3* db, int version, std::int64_t run_id) {
  auto s = prepare(db, (run_columns(version) + " WHERE r.id = ?1").c_str());
  if (!s) {
    return fail(s.error());
  }
  sqlite3_bind_int64(s->get(), 1, run_id);
  const int rc = sqlite3_step(s->get());
  if (rc == SQLITE_ROW) {
    return run_from_row(s->get());
  }
  if (rc == SQLITE_DONE) {
    return fail("no such run");
  }
  return fail(sqlite_error(db, "read run " + std::to_string(run_id)));
}

}  // namespace

namespace {

constexpr const char* kCalibrationColumns =
    "SELECT id, created, run_id, model, k, k_std, n, n_std, contact_width, chi2_per_dof, valid, "
    "reason FROM pad_calibrations";

std::optional<double> column_optional_double(sqlite3_stmt* s, int i) {
  if (sqlite3_column_type(s, i) == SQLITE_NULL) {
    return std::nullopt;
  }
  return sqlite3_column_double(s, i);
}

PadCalibration calibration_from_row(sqlite3_stmt* s) {
  PadCalibration c;
  c.id = sqlite3_column_int64(s, 0);
  c.created = column_text(s, 1);
  if (sqlite3_column_type(s, 2) != SQLITE_NULL) {
    c.run_id = sqlite3_column_int64(s, 2);
  }
  c.pad.model = column_text(s, 3);
  c.pad.k = sqlite3_column_double(s, 4);
  c.pad.std = column_optional_double(s, 5);
  c.pad.n = sqlite3_column_double(s, 6);
  c.pad.n_std = column_optional_double(s, 7);
  c.contact_width = column_optional_double(s, 8);
  c.chi2_per_dof = column_optional_double(s, 9);
  c.valid = sqlite3_column_int(s, 10) != 0;
  c.reason = column_optional(s, 11);
  return c;
}

Result<std::vector<PadCalibration>> calibrations_on(sqlite3* db, const std::string& tail) {
  auto s = prepare(db, (std::string(kCalibrationColumns) + tail).c_str());
  if (!s) {
    return fail(s.error());
  }
  std::vector<PadCalibration> out;
  int rc = 0;
  while ((rc = sqlite3_step(s->get())) == SQLITE_ROW) {
    out.push_back(calibration_from_row(s->get()));
  }
  if (rc != SQLITE_DONE) {
    return fail(sqlite_error(db, "read pad calibrations"));
  }
  return out;
}

}  // namespace

Result<std::optional<PadCalibration>> Store::latest_pad_calibration() {
  std::lock_guard lock(impl_->reader_mutex);
  auto list = calibrations_on(impl_->reader_db.get(), " WHERE valid = 1 ORDER BY id DESC LIMIT 1");
  if (!list) {
    return fail(list.error());
  }
  if (list->empty()) {
    return std::optional<PadCalibration>();
  }
  return std::optional<PadCalibration>(std::move(list->front()));
}

Result<std::vector<PadCalibration>> Store::list_pad_calibrations() {
  std::lock_guard lock(impl_->reader_mutex);
  return calibrations_on(impl_->reader_db.get(), " ORDER BY id");
}

Result<std::vector<RunInfo>> Store::list_runs() {
  std::lock_guard lock(impl_->reader_mutex);
  return list_runs_on(impl_->reader_db.get(), kSchemaVersion);
}

Result<RunInfo> Store::get_run(std::int64_t run_id) {
  std::lock_guard lock(impl_->reader_mutex);
  return get_run_on(impl_->reader_db.get(), kSchemaVersion, run_id);
}

Status Store::export_trace(std::int64_t run_id, std::ostream& out) {
  std::lock_guard lock(impl_->reader_mutex);
  sqlite3* db = impl_->reader_db.get();
  // One read transaction: the header and the lines come from the same snapshot.
  if (auto st = exec(db, "BEGIN"); !st) {
    return fail("export run " + std::to_string(run_id) + ": " + st.error().message);
  }
  struct EndRead {
    sqlite3* db;
    ~EndRead() { (void)exec(db, "COMMIT"); }
  } end_read{db};
  auto h = prepare(db, "SELECT trace_header FROM runs WHERE id = ?1");
  if (!h) {
    return fail(h.error());
  }
  sqlite3_bind_int64(h->get(), 1, run_id);
  int rc = sqlite3_step(h->get());
  if (rc == SQLITE_DONE) {
    return fail("no such run");
  }
  if (rc != SQLITE_ROW) {
    return fail(sqlite_error(db, "export run " + std::to_string(run_id)));
  }
  out << column_text(h->get(), 0) << '\n';
  auto s = prepare(db,
                   "SELECT line FROM (SELECT seq, line FROM samples WHERE run_id = ?1 "
                   "UNION ALL SELECT seq, line FROM events WHERE run_id = ?1) ORDER BY seq");
  if (!s) {
    return fail(s.error());
  }
  sqlite3_bind_int64(s->get(), 1, run_id);
  while ((rc = sqlite3_step(s->get())) == SQLITE_ROW) {
    const auto* p = sqlite3_column_text(s->get(), 0);
    out.write(reinterpret_cast<const char*>(p), sqlite3_column_bytes(s->get(), 0));
    out.put('\n');
  }
  if (rc != SQLITE_DONE) {
    return fail(sqlite_error(db, "export run " + std::to_string(run_id)));
  }
  if (!out) {
    return fail("export run " + std::to_string(run_id) + ": write error");
  }
  return {};
}

StoreStats Store::stats() const {
  StoreStats s;
  s.appended = impl_->appended.load();
  s.written = impl_->written.load();
  s.dropped_queue_full = impl_->dropped.load();
  s.rejected = impl_->rejected.load();
  s.lost_write_error = impl_->lost.load();
  s.write_errors = impl_->write_errors.load();
  s.batches = impl_->batches.load();
  return s;
}

struct StoreReader::Impl {
  Db db;
  int version = 0;
};

StoreReader::StoreReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StoreReader::~StoreReader() = default;

Result<std::unique_ptr<StoreReader>> StoreReader::open(const std::filesystem::path& path,
                                                       std::chrono::milliseconds busy_timeout) {
  const std::string where = "store " + path.string() + ": ";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return fail(where + "no such file");
  }
  sqlite3* raw = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr);
  Db db(raw);
  if (rc != SQLITE_OK) {
    return fail(where + sqlite_error(raw, "open read-only"));
  }
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, static_cast<int>(busy_timeout.count()));
  auto version = user_version(raw);
  if (!version) {
    return fail(where + version.error().message);
  }
  if (*version == 0) {
    return fail(where + "not a palpa store (schema version 0: palpad never opened it)");
  }
  if (*version < 0 || *version > kSchemaVersion) {
    return fail(where + "schema version " + std::to_string(*version) +
                (*version < 0 ? " is not palpa's"
                              : " is newer than this program knows (" +
                                    std::to_string(kSchemaVersion) + ")"));
  }
  auto impl = std::make_unique<Impl>();
  impl->db = std::move(db);
  impl->version = *version;
  return std::unique_ptr<StoreReader>(new StoreReader(std::move(impl)));
}

int StoreReader::schema_version() const {
  return impl_->version;
}

Result<std::vector<RunInfo>> StoreReader::list_runs() {
  return list_runs_on(impl_->db.get(), impl_->version);
}

Result<RunInfo> StoreReader::get_run(std::int64_t run_id) {
  return get_run_on(impl_->db.get(), impl_->version, run_id);
}

}  // namespace palpa::store
