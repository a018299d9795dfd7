// Status codes (protocols.md §1.4), system-state flags (§1.5) and grasping states (§1.6).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace palpa::wsg50 {

// Every response payload starts with one of these (uint16 LE, §1.3). The enum's underlying type
// holds any value the wire carries, so an unknown code survives decoding and is reported as such.
enum class StatusCode : std::uint16_t {
  kSuccess = 0,
  kNotAvailable = 1,
  kNoSensor = 2,
  kNotInitialized = 3,
  kAlreadyRunning = 4,
  kFeatureNotSupported = 5,
  kInconsistentData = 6,
  kTimeout = 7,
  kReadError = 8,
  kWriteError = 9,
  kInsufficientResources = 10,
  kChecksumError = 11,
  kNoParamExpected = 12,
  kNotEnoughParams = 13,
  kCmdUnknown = 14,
  kCmdFormatError = 15,
  kAccessDenied = 16,
  kAlreadyOpen = 17,
  kCmdFailed = 18,
  kCmdAborted = 19,
  kInvalidHandle = 20,
  kNotFound = 21,
  kNotOpen = 22,
  kIoError = 23,
  kInvalidParameter = 24,
  kIndexOutOfBounds = 25,
  kCmdPending = 26,
  kOverrun = 27,
  kRangeError = 28,
  kAxisBlocked = 29,
  kFileExists = 30,
};

// "E_SUCCESS", …, or "status 42" for a code §1.4 does not list.
std::string status_name(StatusCode s);
bool is_known_status(std::uint16_t code) noexcept;

// §1.5: bit numbers of the uint32 returned by 0x40.
enum class StateFlag : std::uint8_t {
  kReferenced = 0,
  kMoving = 1,
  kBlockedMinus = 2,
  kBlockedPlus = 3,
  kSoftLimitMinus = 4,
  kSoftLimitPlus = 5,
  kAxisStopped = 6,
  kTargetPosReached = 7,
  kOverdriveMode = 8,  // "reserved" in two sources (§1.5, §4)
  kForceControlMode = 9,
  kFastStop = 12,
  kTempWarning = 13,
  kTempFault = 14,
  kPowerFault = 15,
  kCurrentFault = 16,
  kFingerFault = 17,
  kCmdFailure = 18,
  kScriptRunning = 19,
  kScriptFailure = 20,
};

struct SystemState {
  std::uint32_t bits = 0;

  constexpr bool has(StateFlag f) const noexcept {
    return (bits >> static_cast<unsigned>(f) & 1U) != 0;
  }
  constexpr void set(StateFlag f, bool on) noexcept {
    const std::uint32_t mask = 1U << static_cast<unsigned>(f);
    bits = on ? (bits | mask) : (bits & ~mask);
  }
  constexpr bool fast_stop() const noexcept { return has(StateFlag::kFastStop); }
  constexpr bool referenced() const noexcept { return has(StateFlag::kReferenced); }
  constexpr bool moving() const noexcept { return has(StateFlag::kMoving); }
  friend constexpr bool operator==(SystemState, SystemState) = default;
};

// "SF_REFERENCED", …; empty for a reserved bit.
std::string_view state_flag_name(unsigned bit);
// "SF_REFERENCED|SF_MOVING" (reserved bits as "bit10").
std::string describe(SystemState s);

// §1.6: the uint8 returned by 0x41; other values are reserved and kept as they are.
enum class GraspingState : std::uint8_t {
  kIdle = 0,
  kGrasping = 1,
  kNoPartFound = 2,
  kPartLost = 3,
  kHolding = 4,
  kReleasing = 5,
  kPositioning = 6,
  kError = 7,
};

std::string grasping_state_name(GraspingState g);

}  // namespace palpa::wsg50
