// Capture rotation (capture_rotation.hpp): the run's capture and the spare opened ahead.
#include "daemon/exploration/capture_rotation.hpp"

#include <unistd.h>

#include <spdlog/spdlog.h>

#include <chrono>
#include <ctime>
#include <filesystem>

#include "capture/pcapng.hpp"

namespace palpa::daemon {

CaptureRotation::CaptureRotation(IoInbox& inbox, const Config& config, Cell& cell,
                                 WorkerThread& worker)
    : inbox_(inbox), config_(config), cell_(cell), worker_(worker) {}

void CaptureRotation::prepare() {
  if (!config_.store.capture || spare_) {
    return;
  }
  const std::uint64_t n = ++opened_;
  worker_.post([this, n] {
    const auto now = std::chrono::system_clock::now();
    const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
    std::tm utc{};
    gmtime_r(&seconds, &utc);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
    capture::RecorderOptions ro;
    ro.path = config_.store.capture_dir /
              ("run-" + std::string(stamp) + "-" + std::to_string(::getpid()) + "-" +
               std::to_string(n) + ".pcapng");
    // Room for the recorded result appended at the run's end (at least 1 MiB is configured).
    ro.max_bytes = config_.store.capture_max_bytes - capture::pcapng::kStatisticsBlockMaxBytes;
    ro.links = capture_links(config_);
    auto recorder = capture::Recorder::open(ro);
    std::shared_ptr<capture::Recorder> ready;
    std::string error;
    if (recorder) {
      ready = std::move(*recorder);
    } else {
      error = ro.path.string() + ": " + recorder.error().message;
    }
    inbox_.post([this, ready, error] {
      error_ = error;
      if (ready) {
        spare_ = ready;
      } else {
        spdlog::error("capture {}", error);
      }
    });
  });
}

void CaptureRotation::start(const RunNote& note) {
  path_.clear();
  if (spare_) {
    recorder_ = std::move(spare_);
    path_ = recorder_->path().string();
    recorder_->annotate(to_comment(note));
    cell_.set_recorder(recorder_.get());
  } else if (config_.store.capture) {
    spdlog::error("run without a capture: {}", error_.empty() ? "not ready yet" : error_);
  }
}

void CaptureRotation::stop_recording() {
  cell_.set_recorder(nullptr);
}

void CaptureRotation::discard() {
  cell_.set_recorder(nullptr);
  if (recorder_) {
    worker_.post([recorder = std::move(recorder_)] {
      const std::filesystem::path unused = recorder->path();
      (void)recorder->close();
      std::error_code ignored;
      std::filesystem::remove(unused, ignored);
    });
    path_.clear();
  }
}

void CaptureRotation::drop() {
  cell_.set_recorder(nullptr);
  recorder_.reset();
}

std::shared_ptr<capture::Recorder> CaptureRotation::take() {
  return std::move(recorder_);
}

void CaptureRotation::close_spare() {
  if (spare_) {
    const std::filesystem::path unused = spare_->path();
    (void)spare_->close();
    spare_.reset();
    std::error_code remove_error;
    std::filesystem::remove(unused, remove_error);
  }
}

nlohmann::json CaptureRotation::status() const {
  if (!recorder_) {
    return nullptr;
  }
  const auto s = recorder_->stats();
  return {{"path", path_},
          {"packets", s.packets_written},
          {"bytes", s.bytes_written},
          {"dropped", s.dropped_queue_full + s.dropped_size_limit + s.dropped_write_error}};
}

}  // namespace palpa::daemon
