// The fingertip sensor's numbers (protocols.md §2): 25 taxels in slot order (§2.4), one 50-byte
// frame per 'a' request, 12-bit counts, volts on a 3.3 V full scale, and the wrench [Fx, Fy, Fz,
// Mx, My, Mz] in N and N·m (§5).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>

namespace palpa::tactile {

inline constexpr std::size_t kTaxelCount = 25;
inline constexpr std::size_t kFrameSize = 2 * kTaxelCount;  // bytes per answer to 'a' (§2.3)
inline constexpr std::uint16_t kMaxCount = 4095;            // 12-bit AD7490 (§2.1)
inline constexpr double kFullScaleVolts = 3.3;              // hosts assume 3.3 V (§2.4, UNCERTAIN)
inline constexpr double kVoltsPerCount = kFullScaleVolts / 4096.0;  // §2.5

// Requests and replies of the lock-step protocol (§2.3).
inline constexpr std::uint8_t kRequestFrame = 'a';
inline constexpr std::uint8_t kRequestHandshake = 'z';
inline constexpr std::uint8_t kHandshakeReply = 'x';

using Frame = std::array<std::uint8_t, kFrameSize>;
using Counts = std::array<std::uint16_t, kTaxelCount>;
using Volts = Eigen::Matrix<double, static_cast<int>(kTaxelCount), 1>;
using Wrench = Eigen::Matrix<double, 6, 1>;  // [Fx, Fy, Fz, Mx, My, Mz]

}  // namespace palpa::tactile
