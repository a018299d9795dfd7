// The configuration's value checks (checks.hpp).
#include "config/checks.hpp"

#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <system_error>

#include "config/yaml_reader.hpp"
#include "palpa/ip_address.hpp"

namespace palpa::daemon::config_schema {

namespace fs = std::filesystem;

void check_ip_address(const std::string& where, const std::string& address) {
  if (!palpa::is_ip_address(address)) {
    fail_at(where, "must be an IP address, got \"" + address + "\"");
  }
}

template <std::size_t N>
void check_baud(const std::string& where, std::uint32_t baud,
                const std::array<std::uint32_t, N>& allowed) {
  if (std::find(allowed.begin(), allowed.end(), baud) == allowed.end()) {
    std::string list;
    for (auto b : allowed) {
      list += (list.empty() ? "" : ", ") + std::to_string(b);
    }
    fail_at(where, "must be one of " + list + ", got " + std::to_string(baud));
  }
}
template void check_baud(const std::string&, std::uint32_t, const std::array<std::uint32_t, 8>&);
template void check_baud(const std::string&, std::uint32_t, const std::array<std::uint32_t, 14>&);

void check_socket_path(const std::string& where, const fs::path& socket) {
  constexpr std::size_t kMaxSocketPath = sizeof(sockaddr_un::sun_path) - 1;
  if (socket.native().size() > kMaxSocketPath) {
    fail_at(where, "must be at most " + std::to_string(kMaxSocketPath) + " bytes long, got " +
                       std::to_string(socket.native().size()));
  }
}

void check_rotation(const std::string& where, const std::array<double, 9>& r) {
  double worst = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      double dot = 0;
      for (std::size_t k = 0; k < 3; ++k) {
        dot += r[3 * i + k] * r[3 * j + k];
      }
      worst = std::max(worst, std::abs(dot - (i == j ? 1.0 : 0.0)));
    }
  }
  // Hand-typed matrices carry 4 or 5 decimals; 1e-3 accepts those and nothing that is not a
  // rotation.
  if (worst > 1e-3) {
    fail_at(where, "must be a rotation matrix: R·Rᵀ differs from I by " + format_number(worst));
  }
  const double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                     r[2] * (r[3] * r[7] - r[4] * r[6]);
  if (det < 0) {
    fail_at(where, "must be a rotation matrix: determinant is " + format_number(det));
  }
}

// The messages are the model loader's for the same failures ("PATH: cannot open the model file").
void check_model_file(const std::string& where, const fs::path& model) {
  std::error_code ec;
  if (!fs::exists(model, ec) || ::access(model.c_str(), R_OK) != 0) {
    fail_at(where, model.string() + ": cannot open the model file");
  }
  if (!fs::is_regular_file(model, ec)) {
    fail_at(where, model.string() + ": not a regular file");
  }
}

}  // namespace palpa::daemon::config_schema
