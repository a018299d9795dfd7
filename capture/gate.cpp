#include "capture/gate.hpp"

#include "drivers/tactile/frame_boundary.hpp"

namespace palpa::capture {

namespace {
std::size_t index(Direction d) {
  return d == Direction::kToDevice ? 0 : 1;
}
constexpr std::size_t kNone = static_cast<std::size_t>(-1);
}  // namespace

CaptureGate::CaptureGate(Device device, GateKind kind) : device_(device), kind_(kind) {
  entries_.reserve(kPrologueRecords);
  arena_.reserve(kPrologueBytes);
}

std::span<const std::uint8_t> CaptureGate::observe(Direction direction, Timestamp time,
                                                   std::span<const std::uint8_t> bytes) {
  const std::size_t d = index(direction);
  if (kind_ == GateKind::kFinger) {
    const tactile::RequestKind kind = direction == Direction::kToDevice
                                          ? tactile::request_kind(bytes)
                                          : tactile::RequestKind::kNone;
    const bool request = kind == tactile::RequestKind::kFrame;
    if (kind == tactile::RequestKind::kHandshake) {
      reset_prologue();  // a (re)connection or a recovery: the session starts over from here
    }
    if (collecting_) {
      if (request) {
        collecting_ = false;
      } else {
        keep(direction, time, bytes);
      }
    }
    if (request && request_armed_) {
      request_armed_ = false;
      request_started_ = true;
    }
    if (armed_ && !open_[0] && request) {
      open_ = {true, true};
    }
    return open_[d] ? bytes : std::span<const std::uint8_t>{};
  }

  const wsg50::BoundaryScan scan = wsg50::scan_frame_boundaries(frames_[d], bytes);
  frames_[d] = scan.end;
  const std::size_t first = scan.first.value_or(kNone);  // the first frame boundary in this chunk
  if (collecting_) {
    if (!closing_) {
      keep(direction, time, bytes);
    } else if (direction == Direction::kFromDevice) {
      keep(direction, time, bytes.first(first == kNone ? bytes.size() : first));
      collecting_ = first == kNone;
    }
  }
  if (armed_ && !open_[d] && first != kNone) {
    open_[d] = true;
    return bytes.subspan(first);
  }
  return open_[d] ? bytes : std::span<const std::uint8_t>{};
}

void CaptureGate::keep(Direction direction, Timestamp time, std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) {
    return;
  }
  if (entries_.size() >= kPrologueRecords || arena_.size() + bytes.size() > kPrologueBytes) {
    overflowed_ = true;
    return;
  }
  entries_.push_back({direction, time, arena_.size(), bytes.size()});
  arena_.insert(arena_.end(), bytes.begin(), bytes.end());
}

void CaptureGate::reset_prologue() {
  entries_.clear();
  arena_.clear();
  collecting_ = true;
  closing_ = false;
  overflowed_ = false;
}

void CaptureGate::connection_lost() {
  reset_prologue();
  frames_ = {};
}

void CaptureGate::session_ready() {
  if (!collecting_) {
    return;
  }
  closing_ = true;
  if (frames_[index(Direction::kFromDevice)].at_boundary()) {
    collecting_ = false;
  }
}

void CaptureGate::arm() {
  armed_ = true;
  open_ = {false, false};
}

void CaptureGate::disarm() {
  armed_ = false;
  open_ = {false, false};
}

bool CaptureGate::take_request_started() {
  const bool started = request_started_;
  request_started_ = false;
  return started;
}

}  // namespace palpa::capture
