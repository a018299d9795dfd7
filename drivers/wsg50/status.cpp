#include "drivers/wsg50/status.hpp"

#include <array>

namespace palpa::wsg50 {
namespace {

constexpr std::array<std::string_view, 31> kStatusNames = {
    "E_SUCCESS",
    "E_NOT_AVAILABLE",
    "E_NO_SENSOR",
    "E_NOT_INITIALIZED",
    "E_ALREADY_RUNNING",
    "E_FEATURE_NOT_SUPPORTED",
    "E_INCONSISTENT_DATA",
    "E_TIMEOUT",
    "E_READ_ERROR",
    "E_WRITE_ERROR",
    "E_INSUFFICIENT_RESOURCES",
    "E_CHECKSUM_ERROR",
    "E_NO_PARAM_EXPECTED",
    "E_NOT_ENOUGH_PARAMS",
    "E_CMD_UNKNOWN",
    "E_CMD_FORMAT_ERROR",
    "E_ACCESS_DENIED",
    "E_ALREADY_OPEN",
    "E_CMD_FAILED",
    "E_CMD_ABORTED",
    "E_INVALID_HANDLE",
    "E_NOT_FOUND",
    "E_NOT_OPEN",
    "E_IO_ERROR",
    "E_INVALID_PARAMETER",
    "E_INDEX_OUT_OF_BOUNDS",
    "E_CMD_PENDING",
    "E_OVERRUN",
    "E_RANGE_ERROR",
    "E_AXIS_BLOCKED",
    "E_FILE_EXISTS",
};

constexpr std::array<std::string_view, 21> kFlagNames = {
    "SF_REFERENCED",
    "SF_MOVING",
    "SF_BLOCKED_MINUS",
    "SF_BLOCKED_PLUS",
    "SF_SOFT_LIMIT_MINUS",
    "SF_SOFT_LIMIT_PLUS",
    "SF_AXIS_STOPPED",
    "SF_TARGET_POS_REACHED",
    "SF_OVERDRIVE_MODE",
    "SF_FORCECNTL_MODE",
    "",
    "",
    "SF_FAST_STOP",
    "SF_TEMP_WARNING",
    "SF_TEMP_FAULT",
    "SF_POWER_FAULT",
    "SF_CURR_FAULT",
    "SF_FINGER_FAULT",
    "SF_CMD_FAILURE",
    "SF_SCRIPT_RUNNING",
    "SF_SCRIPT_FAILURE",
};

constexpr std::array<std::string_view, 8> kGraspNames = {
    "IDLE",    "GRASPING",  "NO_PART_FOUND", "PART_LOST",
    "HOLDING", "RELEASING", "POSITIONING",   "ERROR",
};

}  // namespace

bool is_known_status(std::uint16_t code) noexcept {
  return code < kStatusNames.size();
}

std::string status_name(StatusCode s) {
  const auto code = static_cast<std::uint16_t>(s);
  if (is_known_status(code)) {
    return std::string(kStatusNames[code]);
  }
  return "status " + std::to_string(code);
}

std::string_view state_flag_name(unsigned bit) {
  return bit < kFlagNames.size() ? kFlagNames[bit] : std::string_view{};
}

std::string describe(SystemState s) {
  std::string out;
  for (unsigned bit = 0; bit < 32; ++bit) {
    if ((s.bits >> bit & 1U) == 0) {
      continue;
    }
    if (!out.empty()) {
      out += '|';
    }
    const auto name = state_flag_name(bit);
    out += name.empty() ? "bit" + std::to_string(bit) : std::string(name);
  }
  return out.empty() ? "0" : out;
}

std::string grasping_state_name(GraspingState g) {
  const auto v = static_cast<std::uint8_t>(g);
  return v < kGraspNames.size() ? std::string(kGraspNames[v]) : "reserved " + std::to_string(v);
}

}  // namespace palpa::wsg50
