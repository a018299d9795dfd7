// The exploration's phases (physics.md §4) and their names as traces, the configuration, the socket
// API and run notes spell them ("pad_calibration"): the one list. Header-only in common/ so that
// the configuration names phases without linking estimation (tools/check_layers).
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace palpa {

enum class Phase { kPadCalibration, kContact, kRotate, kSqueeze, kSlide };
inline constexpr std::array<Phase, 5> kAllPhases{Phase::kPadCalibration, Phase::kContact,
                                                 Phase::kRotate, Phase::kSqueeze, Phase::kSlide};

constexpr const char* phase_name(Phase phase) {
  switch (phase) {
    case Phase::kPadCalibration:
      return "pad_calibration";
    case Phase::kContact:
      return "contact";
    case Phase::kRotate:
      return "rotate";
    case Phase::kSqueeze:
      return "squeeze";
    case Phase::kSlide:
      return "slide";
  }
  return "contact";
}

// The phase named `name`; nullopt for any other text.
constexpr std::optional<Phase> phase_from_name(std::string_view name) {
  for (Phase p : kAllPhases) {
    if (name == phase_name(p)) {
      return p;
    }
  }
  return std::nullopt;
}

}  // namespace palpa
