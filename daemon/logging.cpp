#include "daemon/logging.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

namespace palpa::daemon {
namespace {

spdlog::level::level_enum to_spdlog(LogLevel level) {
  switch (level) {
    case LogLevel::kTrace:
      return spdlog::level::trace;
    case LogLevel::kDebug:
      return spdlog::level::debug;
    case LogLevel::kInfo:
      return spdlog::level::info;
    case LogLevel::kWarn:
      return spdlog::level::warn;
    case LogLevel::kError:
      return spdlog::level::err;
    case LogLevel::kCritical:
      return spdlog::level::critical;
    case LogLevel::kOff:
      return spdlog::level::off;
  }
  return spdlog::level::info;
}

LogLevel from_spdlog(spdlog::level::level_enum level) {
  switch (level) {
    case spdlog::level::trace:
      return LogLevel::kTrace;
    case spdlog::level::debug:
      return LogLevel::kDebug;
    case spdlog::level::info:
      return LogLevel::kInfo;
    case spdlog::level::warn:
      return LogLevel::kWarn;
    case spdlog::level::err:
      return LogLevel::kError;
    case spdlog::level::critical:
      return LogLevel::kCritical;
    default:
      return LogLevel::kOff;
  }
}

// %N: the "<N>" prefix of sd-daemon(3), so journald records each line with its priority.
class SyslogPriorityFlag final : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm& /*tm*/,
              spdlog::memory_buf_t& dest) override {
    const int p = syslog_priority(from_spdlog(msg.level));
    dest.push_back('<');
    dest.push_back(static_cast<char>('0' + p));
    dest.push_back('>');
  }
  std::unique_ptr<custom_flag_formatter> clone() const override {
    return std::make_unique<SyslogPriorityFlag>();
  }
};

}  // namespace

int syslog_priority(LogLevel level) {
  switch (level) {
    case LogLevel::kTrace:
    case LogLevel::kDebug:
      return 7;
    case LogLevel::kInfo:
      return 6;
    case LogLevel::kWarn:
      return 4;
    case LogLevel::kError:
      return 3;
    case LogLevel::kCritical:
    case LogLevel::kOff:
      return 2;
  }
  return 6;
}

LogStyle detect_log_style() {
  // systemd.exec(5): JOURNAL_STREAM is "device:inode" of the stream connected to the journal; it is
  // inherited by children whose stderr may point elsewhere, so compare it with our stderr.
  // read once at start, before palpad starts a thread.
  // NOLINTNEXTLINE(concurrency-mt-unsafe)
  if (const char* js = std::getenv("JOURNAL_STREAM"); js != nullptr && *js != '\0') {
    struct stat st {};
    unsigned long long dev = 0;
    unsigned long long ino = 0;
    if (std::sscanf(js, "%llu:%llu", &dev, &ino) == 2 && fstat(STDERR_FILENO, &st) == 0 &&
        static_cast<unsigned long long>(st.st_dev) == dev &&
        static_cast<unsigned long long>(st.st_ino) == ino) {
      return LogStyle::kJournald;
    }
  }
  return isatty(STDERR_FILENO) == 1 ? LogStyle::kTerminal : LogStyle::kPlain;
}

void setup_logging(LogStyle style, LogLevel level) {
  std::shared_ptr<spdlog::logger> logger;
  auto formatter = std::make_unique<spdlog::pattern_formatter>();
  switch (style) {
    case LogStyle::kTerminal: {
      auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
      logger = std::make_shared<spdlog::logger>("palpad", sink);
      formatter->set_pattern("%H:%M:%S.%e %^%-5l%$ %v");
      break;
    }
    case LogStyle::kJournald: {
      auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
      logger = std::make_shared<spdlog::logger>("palpad", sink);
      // journald adds the time and the unit; the line carries only the priority and the text.
      formatter->add_flag<SyslogPriorityFlag>('N').set_pattern("%N%v");
      break;
    }
    case LogStyle::kPlain: {
      auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
      logger = std::make_shared<spdlog::logger>("palpad", sink);
      formatter->set_pattern("%Y-%m-%d %H:%M:%S.%e [%l] %v");
      break;
    }
  }
  logger->set_formatter(std::move(formatter));
  logger->set_level(to_spdlog(level));
  logger->flush_on(spdlog::level::trace);
  spdlog::set_default_logger(logger);
}

void set_log_level(LogLevel level) {
  spdlog::set_level(to_spdlog(level));
}

void flush_log() {
  spdlog::default_logger()->flush();
}

}  // namespace palpa::daemon
