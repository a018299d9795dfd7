// The systemd units: systemd-analyze verify accepts them, and the sandbox rates at most 2.0 in
// `systemd-analyze security` while still granting what palpad needs.
#include <gtest/gtest.h>

#include <unistd.h>

#include <regex>
#include <string>

#include "process.hpp"

namespace palpa::test {
namespace {

namespace fs = std::filesystem;

std::string find_systemd_analyze() {
  for (const char* p : {"/usr/bin/systemd-analyze", "/bin/systemd-analyze"}) {
    if (::access(p, X_OK) == 0) {
      return p;
    }
  }
  return {};
}

std::string unit(const std::string& name) {
  return read_file(fs::path(PALPA_SOURCE_DIR) / "systemd" / name);
}

// The units as installed: ExecStart names the palpad just built (verify wants it to exist).
void install_units(const TempDir& dir) {
  std::string service = unit("palpad.service");
  const std::string from = "/usr/bin/palpad";
  service.replace(service.find(from), from.size(), palpad_binary().string());
  write_file(dir / "palpad.service", service);
  write_file(dir / "palpad.socket", unit("palpad.socket"));
}

TEST(DaemonSystemdUnits, GrantWhatPalpadNeeds) {
  const std::string s = unit("palpad.service");
  for (const char* line :
       {"Type=notify", "WatchdogSec=", "ExecReload=/bin/kill -HUP $MAINPID",
        "LimitRTPRIO=", "LimitMEMLOCK=infinity", "RestrictRealtime=no", "CAP_SYS_NICE",
        "DeviceAllow=char-ttyS rw", "DeviceAllow=char-ttyUSB rw", "DeviceAllow=char-ttyACM rw",
        "RestrictAddressFamilies=AF_UNIX AF_INET AF_INET6", "Requires=palpad.socket"}) {
    EXPECT_NE(s.find(line), std::string::npos) << line;
  }
  const std::string sock = unit("palpad.socket");
  EXPECT_NE(sock.find("ListenStream=/run/palpa/palpad.sock"), std::string::npos);
  EXPECT_NE(sock.find("SocketMode=0660"), std::string::npos);
  EXPECT_NE(unit("palpa.sysusers.conf").find("m     palpa  dialout"), std::string::npos);
  EXPECT_NE(unit("palpa.tmpfiles.conf").find("/run/palpa "), std::string::npos);
}

TEST(DaemonSystemdUnits, Verify) {
  const std::string analyze = find_systemd_analyze();
  if (analyze.empty()) {
    GTEST_SKIP() << "systemd-analyze not installed (Debian package systemd): units not verified";
  }
  TempDir dir;
  install_units(dir);
  const auto r = run({analyze, "verify", "--man=no", (dir / "palpad.service").string(),
                      (dir / "palpad.socket").string()});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.err, "") << "verify warns";
}

TEST(DaemonSystemdUnits, SecurityExposureAtMostTwo) {
  const std::string analyze = find_systemd_analyze();
  if (analyze.empty()) {
    GTEST_SKIP() << "systemd-analyze not installed (Debian package systemd): exposure not rated";
  }
  TempDir dir;
  install_units(dir);
  const auto r =
      run({analyze, "security", "--offline=yes", "--no-pager", (dir / "palpad.service").string()});
  const std::regex overall(R"(Overall exposure level for palpad\.service: ([0-9]+\.[0-9]+))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, overall)) << r.out << r.err;
  const double exposure = std::stod(m[1].str());
  std::cout << "systemd-analyze security --offline=yes palpad.service: " << exposure << "\n";
  EXPECT_LE(exposure, 2.0) << r.out;
}

}  // namespace
}  // namespace palpa::test
