// Capture rotation (docs/capture.md, "A run's capture"): each run is recorded to its own pcapng
// file. Opening a recorder zeroes its queue, tens of ms the cycle cannot wait, so the capture of
// the next run is opened ahead on the worker (the spare); a run's start takes it, annotates it with
// the run note and hands it to the cell; the run's end hands it to the finishing (which closes it
// with the recorded result), and a new spare is opened. A run that never started deletes its file.
//
// io_context thread only; the opening and the closing run on the worker.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>

#include "capture/recorder.hpp"
#include "config/config.hpp"
#include "daemon/cell/cell.hpp"
#include "daemon/cell/run_note.hpp"
#include "palpa/io_inbox.hpp"
#include "palpa/worker_thread.hpp"

namespace palpa::daemon {

class CaptureRotation {
 public:
  CaptureRotation(IoInbox& inbox, const Config& config, Cell& cell, WorkerThread& worker);
  CaptureRotation(const CaptureRotation&) = delete;
  CaptureRotation& operator=(const CaptureRotation&) = delete;

  // Opens the next run's capture ahead, on the worker, unless captures are off or one is ready.
  void prepare();
  // A run starts: the spare becomes its capture, with `note` first, recording from now on. (No
  // spare: the run goes without a capture, logged when captures are configured.)
  void start(const RunNote& note);
  // The cell records no more (the run's last cycle is in the capture).
  void stop_recording();
  // The run did not start: its capture is closed and deleted (on the worker).
  void discard();
  // The run could not be created: its capture is forgotten (as it always was: the file stays).
  void drop();
  // The run ended: its capture, for the finishing to close with the recorded result.
  std::shared_ptr<capture::Recorder> take();
  // palpad stopping: the spare, opened for a next run that will not come, is closed and deleted.
  void close_spare();

  // The current run's capture file ("" without one).
  const std::string& path() const { return path_; }
  // The `capture` member of the explorer status while a run records; null otherwise.
  nlohmann::json status() const;

 private:
  IoInbox& inbox_;  // the worker's answers to the io thread
  const Config& config_;
  Cell& cell_;
  WorkerThread& worker_;
  std::shared_ptr<capture::Recorder> recorder_;
  std::shared_ptr<capture::Recorder> spare_;  // opened ahead for the next run
  std::string error_;                         // why the latest spare did not open
  std::string path_;
  std::uint64_t opened_ = 0;  // captures opened: the file name's counter
};

}  // namespace palpa::daemon
