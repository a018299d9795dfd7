// The run store: explorations, their samples and events (palpa-trace v1 lines), their estimates and
// their capture file, in one SQLite database (docs/store.md).
//
// Writes go through one writer thread that owns the writing connection: append_sample/append_event
// are safe on the cycle path (a copy into a preallocated lock-free queue; a full queue is counted,
// never waited for), the writer commits them in batches. begin_run, finish_run and flush are called
// off the cycle path and wait for their commit. Reads (list_runs, get_run, export_trace) run on the
// caller's thread with their own connection and see every committed batch.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "estimation/estimate.hpp"
#include "estimation/trace.hpp"
#include "palpa/result.hpp"

namespace palpa::store {

enum class RunStatus { kRunning, kFinished, kAborted, kInterrupted };
const char* to_string(RunStatus status);
std::optional<RunStatus> run_status_from_string(std::string_view text);

// The reason a run still `running` at open gets: the daemon stopped (crash, kill -9, power loss)
// while it was in progress.
inline constexpr const char* kInterruptedReason = "daemon stopped while the run was in progress";

// The schema version this build writes; a database with a newer one is refused (docs/store.md).
inline constexpr int kSchemaVersion = 3;

struct StoreOptions {
  std::size_t queue_capacity = 8192;             // rows waiting for the writer: 8 s at 1 kHz, ~5 MB
  std::chrono::milliseconds batch_period{50};    // longest time a row waits for its commit
  std::size_t batch_rows = 2000;                 // most rows in one transaction
  std::chrono::milliseconds busy_timeout{5000};  // waiting for another process's write lock
};

struct RunStart {
  std::optional<std::string> label;
  std::string configuration;  // the configuration the run used, as text (YAML)
  std::string capture_path;   // the run's capture file ("" when capture is off)
  // Becomes line 1 of the exported trace; `created` defaults to the run's start time.
  estimation::TraceHeader header;
};

struct RunInfo {
  std::int64_t id = 0;
  std::optional<std::string> label;
  std::string started;               // ISO 8601 UTC, e.g. "2026-12-13T10:00:00.123Z"
  std::optional<std::string> ended;  // null while running and for an interrupted run
  RunStatus status = RunStatus::kRunning;
  std::optional<std::string> reason;
  std::string configuration;
  std::string capture_path;
  std::optional<std::string> estimate_json;  // the latest estimate (interfaces.md shape)
  // The recognition made with that estimate (the recognize JSON of interfaces.md), when palpad had
  // a model; null otherwise and for runs stored before schema 2.
  std::optional<std::string> recognition_json;
  std::int64_t samples = 0;
  std::int64_t events = 0;
};

// A pad calibration (docs/store.md, schema 3): the pad model a `calibrate_pad` run measured, with
// its spread, when and from which run; palpad uses the newest valid one for every later run. An
// invalid one (the object was not rigid, the fit failed) is kept with its reason, for the record.
struct PadCalibration {
  std::int64_t id = 0;                  // assigned by add_pad_calibration
  std::string created;                  // ISO 8601 UTC, assigned by add_pad_calibration
  std::optional<std::int64_t> run_id;   // the run it came from (null once that run is deleted)
  estimation::PadEstimate pad;          // model, k, n, std (of k), n_std
  std::optional<double> contact_width;  // m
  std::optional<double> chi2_per_dof;
  bool valid = true;
  std::optional<std::string> reason;  // why it is not valid
};

// Counters since open; all rows are accounted for: appended = written + dropped + rejected + lost.
struct StoreStats {
  std::uint64_t appended = 0;  // rows accepted into the queue
  std::uint64_t written = 0;   // rows committed
  std::uint64_t dropped_queue_full = 0;
  std::uint64_t rejected = 0;  // unknown or finished run, or a line that is not a trace line
  std::uint64_t lost_write_error =
      0;                           // rows of a transaction the database refused (disk full, I/O)
  std::uint64_t write_errors = 0;  // failed transactions
  std::uint64_t batches = 0;       // committed transactions
};

class Store {
 public:
  // Opens (creating if needed) the database, applies the pending migrations, marks every run still
  // `running` as `interrupted`, and starts the writer thread. A schema newer than kSchemaVersion is
  // an error and leaves the file unchanged.
  static Result<std::unique_ptr<Store>> open(const std::filesystem::path& path,
                                             StoreOptions options = {});

  ~Store();  // commits what is queued, stops the writer
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Off the cycle path: inserts the run (status running) and returns its id once committed.
  Result<std::int64_t> begin_run(const RunStart& start);

  // Cycle-safe (no allocation, no lock, no system call): queues one sample or one event of a
  // running run. False when the queue is full (counted in dropped_queue_full). The event's reason
  // is cut to kMaxReasonBytes.
  bool append_sample(std::int64_t run_id, const estimation::Sample& sample) noexcept;
  bool append_event(std::int64_t run_id, const estimation::Event& event) noexcept;
  static constexpr std::size_t kMaxReasonBytes = 200;

  // Off the cycle path: one palpa-trace line (a sample or an event, without the newline) as text.
  // The writer checks it is a JSON object with a finite `t`; anything else is rejected and counted.
  bool append_line(std::int64_t run_id, std::string line);

  // Off the cycle path: after every row queued before it, ends the run (finished, aborted or
  // interrupted) with its reason and estimate (interfaces.md JSON, or null when none was made) and
  // the recognition made from that estimate (kept only together with an estimate), and waits until
  // that is durably committed.
  Status finish_run(std::int64_t run_id, RunStatus status, std::optional<std::string> reason,
                    std::optional<std::string> estimate_json,
                    std::optional<std::string> recognition_json = std::nullopt);

  // Off the cycle path: stores a pad calibration (its id and date are set here) and waits until it
  // is durably committed; returns it as stored.
  Result<PadCalibration> add_pad_calibration(PadCalibration calibration);
  // The newest valid pad calibration (by id, the order they were added), nullopt when none.
  Result<std::optional<PadCalibration>> latest_pad_calibration();
  // Every pad calibration, oldest first.
  Result<std::vector<PadCalibration>> list_pad_calibrations();

  // Waits until every row queued before the call is committed (or lost, see stats()).
  Status flush();

  // Reads, on the caller's thread.
  Result<std::vector<RunInfo>> list_runs();
  Result<RunInfo> get_run(std::int64_t run_id);
  // The run as palpa-trace v1: its header line, then its samples and events in the order they were
  // appended. The same run exports to the same bytes every time.
  Status export_trace(std::int64_t run_id, std::ostream& out);

  // Marks every `running` run interrupted (open does this); returns how many it marked. Only for a
  // database no live daemon writes to.
  Result<int> mark_interrupted_runs();

  StoreStats stats() const;

  struct Impl;

 private:
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// A store file read by another program (palpactl model train --db) while palpad may be writing it:
// a read-only connection, no migration, no marking of interrupted runs, no writer thread. The file
// must exist and carry a schema this build knows (an older one is read as it is: its missing
// columns read as null).
class StoreReader {
 public:
  static Result<std::unique_ptr<StoreReader>> open(
      const std::filesystem::path& path,
      std::chrono::milliseconds busy_timeout = std::chrono::milliseconds{5000});
  ~StoreReader();
  StoreReader(const StoreReader&) = delete;
  StoreReader& operator=(const StoreReader&) = delete;

  int schema_version() const;
  Result<std::vector<RunInfo>> list_runs();
  Result<RunInfo> get_run(std::int64_t run_id);

  struct Impl;

 private:
  explicit StoreReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace palpa::store
