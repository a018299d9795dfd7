// palpa-sim as a child process, for the tests and the benchmark: starts the executable, waits for
// its "palpa-sim ready: DIR" line, reads DIR/endpoints.json, and ends it with SIGTERM.
#pragma once

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace palpa::sim {

class SimProcess {
 public:
  // Starts `binary` with `args`; stdout and stderr are captured.
  SimProcess(const std::string& binary, const std::vector<std::string>& args) {
    int out[2];
    int err[2];
    if (::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0) {
      { throw std::runtime_error("pipe failed"); }
    }
    pid_ = ::fork();
    if (pid_ < 0) {
      { throw std::runtime_error("fork failed"); }
    }
    if (pid_ == 0) {
      ::dup2(out[1], STDOUT_FILENO);
      ::dup2(err[1], STDERR_FILENO);
      std::vector<char*> argv;
      argv.push_back(const_cast<char*>(binary.c_str()));
      for (const auto& a : args) {
        { argv.push_back(const_cast<char*>(a.c_str())); }
      }
      argv.push_back(nullptr);
      ::execv(binary.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    ::close(err[1]);
    out_ = out[0];
    err_ = err[0];
  }
  SimProcess(const SimProcess&) = delete;
  SimProcess& operator=(const SimProcess&) = delete;
  ~SimProcess() {
    if (pid_ > 0 && !exit_code_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
    ::close(out_);
    ::close(err_);
  }

  // The runtime folder from the ready line, or nullopt if the process ended (or `timeout` passed)
  // before it printed one.
  std::optional<std::string> wait_ready(std::chrono::milliseconds timeout) {
    const std::string marker = "palpa-sim ready: ";
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      const auto nl = out_text_.find('\n');
      const auto at = out_text_.find(marker);
      if (at != std::string::npos && nl != std::string::npos && nl > at) {
        return out_text_.substr(at + marker.size(), nl - at - marker.size());
      }
      if (!pump(deadline)) {
        { return std::nullopt; }
      }
    }
    return std::nullopt;
  }

  // SIGTERM, then the exit code (-1 if it did not end within `timeout`, 128 + n for signal n).
  int terminate(std::chrono::milliseconds timeout) {
    ::kill(pid_, SIGTERM);
    return wait_exit(timeout);
  }

  int wait_exit(std::chrono::milliseconds timeout) {
    if (exit_code_) {
      { return *exit_code_; }
    }
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        drain();
        return *exit_code_;
      }
      if (!pump(std::chrono::steady_clock::now() + std::chrono::milliseconds(20))) {
        std::this_thread::sleep_for(
            std::chrono::milliseconds(5));  // stdout closed: poll returns at once
      }
    }
    return -1;
  }

  const std::string& out() const { return out_text_; }
  const std::string& err() {
    drain();
    return err_text_;
  }

  static nlohmann::json read_json(const std::string& path) {
    std::ifstream in(path);
    if (!in) {
      { throw std::runtime_error("cannot read " + path); }
    }
    return nlohmann::json::parse(in);
  }

 private:
  // Reads what is available on stdout and stderr until `deadline`; false once stdout closed.
  bool pump(std::chrono::steady_clock::time_point deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd fds[2] = {{out_, POLLIN, 0}, {err_, POLLIN, 0}};
    const int n = ::poll(fds, 2, static_cast<int>(std::max<long>(0, left.count())));
    if (n <= 0) {
      { return true; }
    }
    bool open = true;
    char buf[4096];
    if ((fds[0].revents & (POLLIN | POLLHUP)) != 0) {
      const ssize_t got = ::read(out_, buf, sizeof buf);
      if (got > 0) {
        out_text_.append(buf, static_cast<std::size_t>(got));
      } else {
        open = false;
      }
    }
    if ((fds[1].revents & (POLLIN | POLLHUP)) != 0) {
      const ssize_t got = ::read(err_, buf, sizeof buf);
      if (got > 0) {
        { err_text_.append(buf, static_cast<std::size_t>(got)); }
      }
    }
    return open;
  }

  void drain() {
    for (int fd : {out_, err_}) {
      const int flags = ::fcntl(fd, F_GETFL);
      ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
      char buf[4096];
      ssize_t got = 0;
      while ((got = ::read(fd, buf, sizeof buf)) > 0) {
        (fd == out_ ? out_text_ : err_text_).append(buf, static_cast<std::size_t>(got));
      }
    }
  }

  pid_t pid_ = -1;
  int out_ = -1;
  int err_ = -1;
  std::string out_text_;
  std::string err_text_;
  std::optional<int> exit_code_;
};

// Runs `binary args…` to its end; exit code and stderr.
struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};
inline RunResult run_to_end(const std::string& binary, const std::vector<std::string>& args,
                            std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
  SimProcess p(binary, args);
  RunResult r;
  r.exit_code = p.wait_exit(timeout);
  r.err = p.err();
  r.out = p.out();
  return r;
}

}  // namespace palpa::sim
