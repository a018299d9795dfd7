// The namespace and its veth pair are made with iproute2's `ip` (run without a shell), the
// controller's socket by a short-lived thread that enters the namespace (setns affects only the
// calling thread).
#include "tools/sim/fri/network_namespace.hpp"

#include <fcntl.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>
#include <thread>
#include <vector>

#include "palpa/errno_text.hpp"

extern char** environ;  // NOLINT(readability-redundant-declaration): posix_spawnp's environment

namespace palpa::sim::fri {
namespace {

constexpr const char* kPrefix = "palpa-sim-";
constexpr const char* kNetnsDir = "/run/netns";  // where `ip netns add` mounts a namespace

// Runs `ip` with `args`; the error names the command and carries what `ip` wrote on stderr.
Status run_ip(const std::vector<std::string>& args) {
  std::vector<std::string> argv_text{"ip"};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::string line;
  for (const auto& a : argv_text) {
    line += (line.empty() ? "" : " ") + a;
  }
  std::vector<char*> argv;
  argv.reserve(argv_text.size() + 1);
  for (auto& a : argv_text) {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  std::array<int, 2> err_pipe{};
  if (::pipe2(err_pipe.data(), O_CLOEXEC) != 0) {
    return fail("`" + line + "`: pipe: " + palpa::errno_text(errno));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = ::posix_spawnp(&pid, "ip", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(err_pipe[1]);
  if (spawned != 0) {
    ::close(err_pipe[0]);
    return fail("`" + line + "`: cannot run ip (iproute2): " + palpa::errno_text(spawned));
  }
  std::string err;
  std::array<char, 512> buf{};
  for (;;) {
    const ssize_t n = ::read(err_pipe[0], buf.data(), buf.size());
    if (n > 0) {
      err.append(buf.data(), static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(err_pipe[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) {
      err.pop_back();
    }
    return fail("`" + line + "` failed" + (err.empty() ? std::string() : ": " + err));
  }
  return {};
}

// Namespaces a palpa-sim that is gone left behind (killed before it could delete its own).
void delete_leftovers() {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(kNetnsDir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(kPrefix, 0) != 0) {
      continue;
    }
    const std::string digits = name.substr(std::string(kPrefix).size());
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos ||
        digits.size() > 9) {
      continue;
    }
    const auto pid = static_cast<pid_t>(std::stol(digits));
    if (::kill(pid, 0) != 0 && errno == ESRCH) {
      (void)run_ip({"netns", "delete", name});
    }
  }
}

// The /30 subnets of 10.213.0.0/16 some interface already uses.
std::set<std::uint32_t> subnets_in_use() {
  std::set<std::uint32_t> used;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) {
    return used;
  }
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_addr != nullptr && a->ifa_addr->sa_family == AF_INET) {
      sockaddr_in in{};
      std::memcpy(&in, a->ifa_addr, sizeof in);
      used.insert(ntohl(in.sin_addr.s_addr) & ~0x3U);
    }
  }
  ::freeifaddrs(list);
  return used;
}

}  // namespace

Result<std::unique_ptr<NetworkNamespace>> NetworkNamespace::create() {
  if (::geteuid() != 0) {
    return fail("--fri-endpoint netns needs root (it creates a network namespace and a veth pair)");
  }
  delete_leftovers();
  const auto pid = static_cast<std::uint32_t>(::getpid());
  const std::string name = kPrefix + std::to_string(pid);
  // Interface names have at most 15 characters (IFNAMSIZ - 1): "psim" + pid (≤ 7 digits) + h/n.
  const std::string host_if = "psim" + std::to_string(pid) + "h";
  const std::string inside_if = "psim" + std::to_string(pid) + "n";
  // A /30 of 10.213.0.0/16 picked from the pid, the next free one if an interface has it.
  const auto used = subnets_in_use();
  std::uint32_t subnet = 0;
  for (std::uint32_t k = 0; k < 16384; ++k) {
    const std::uint32_t candidate = (10U << 24U) | (213U << 16U) | (((pid + k) % 16384U) << 2U);
    if (used.count(candidate) == 0) {
      subnet = candidate;
      break;
    }
  }
  if (subnet == 0) {
    return fail("--fri-endpoint netns: every /30 of 10.213.0.0/16 is in use");
  }
  const asio::ip::address_v4 host(subnet + 1);
  const asio::ip::address_v4 inside(subnet + 2);
  if (auto s = run_ip({"netns", "add", name}); !s) {
    return fail(s.error().message);
  }
  // From here on the destructor deletes the namespace, and with it the pair, on any failure.
  std::unique_ptr<NetworkNamespace> ns(new NetworkNamespace(name, host_if, host, inside));
  const std::vector<std::vector<std::string>> steps{
      {"link", "add", host_if, "type", "veth", "peer", "name", inside_if, "netns", name},
      {"addr", "add", host.to_string() + "/30", "dev", host_if},
      {"link", "set", host_if, "up"},
      {"-n", name, "addr", "add", inside.to_string() + "/30", "dev", inside_if},
      {"-n", name, "link", "set", inside_if, "up"},
      {"-n", name, "link", "set", "lo", "up"},
  };
  for (const auto& step : steps) {
    if (auto s = run_ip(step); !s) {
      return fail(s.error().message);
    }
  }
  return ns;
}

NetworkNamespace::~NetworkNamespace() {
  (void)run_ip({"netns", "delete", name_});
}

Result<int> NetworkNamespace::open_udp_socket() const {
  const std::string path = std::string(kNetnsDir) + "/" + name_;
  int fd = -1;
  std::string error;
  std::thread enter([&] {
    const int ns_fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (ns_fd < 0) {
      error = "open " + path + ": " + palpa::errno_text(errno);
      return;
    }
    if (::setns(ns_fd, CLONE_NEWNET) != 0) {
      error = "setns " + path + ": " + palpa::errno_text(errno);
      ::close(ns_fd);
      return;
    }
    ::close(ns_fd);
    fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) {
      error = "socket in " + name_ + ": " + palpa::errno_text(errno);
    }
  });
  enter.join();
  if (fd < 0) {
    return fail(error);
  }
  return fd;
}

}  // namespace palpa::sim::fri
