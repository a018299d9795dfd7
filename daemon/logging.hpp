// palpad's log: spdlog on stderr. On a terminal a human format with colour; under journald
// (JOURNAL_STREAM names our stderr) plain lines with a "<N>" syslog priority prefix that journald
// turns into the entry's priority; otherwise (a file, a pipe) plain timestamped lines.
#pragma once

#include <string_view>

#include "config/config.hpp"

namespace palpa::daemon {

enum class LogStyle { kTerminal, kJournald, kPlain };

// Which style stderr calls for.
LogStyle detect_log_style();

// Installs the default logger for the style and sets the level. Safe to call again.
void setup_logging(LogStyle style, LogLevel level);

void set_log_level(LogLevel level);

// The syslog priority journald gets for a level (RFC 5424: 7 debug … 2 critical).
int syslog_priority(LogLevel level);

void flush_log();

}  // namespace palpa::daemon
