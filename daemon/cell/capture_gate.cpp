#include "daemon/cell/capture_gate.hpp"

#include "drivers/tactile/types.hpp"
#include "drivers/wsg50/frame.hpp"

namespace palpa::daemon {

namespace {
std::size_t index(capture::Direction d) { return d == capture::Direction::kToDevice ? 0 : 1; }
constexpr std::size_t kNone = static_cast<std::size_t>(-1);
}  // namespace

CaptureGate::CaptureGate(capture::Device device, GateKind kind) : device_(device), kind_(kind) {
  entries_.reserve(kPrologueRecords);
  arena_.reserve(kPrologueBytes);
}

void CaptureGate::FrameTracker::feed(std::uint8_t byte) {
  if (left > 0) {
    --left;
    return;
  }
  if (header < wsg50::kPreambleSize) {
    // Bytes outside a frame (none from a working gripper) wait for the next preamble, as the
    // session's parser does.
    header = byte == wsg50::kPreambleByte ? header + 1 : 0;
    return;
  }
  if (header == wsg50::kPreambleSize) {  // the command id
    ++header;
    return;
  }
  if (header == wsg50::kPreambleSize + 1) {
    length = byte;
    ++header;
    return;
  }
  length |= static_cast<std::size_t>(byte) << 8;
  header = 0;
  left = length + 2;  // payload and CRC
}

std::span<const std::uint8_t> CaptureGate::observe(capture::Direction direction, capture::Timestamp time,
                                                   std::span<const std::uint8_t> bytes) {
  const std::size_t d = index(direction);
  if (kind_ == GateKind::kFinger) {
    const bool to_device = direction == capture::Direction::kToDevice && !bytes.empty();
    const bool request = to_device && bytes[0] == tactile::kRequestFrame;
    if (to_device && bytes[0] == tactile::kRequestHandshake) {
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

  FrameTracker& frames = frames_[d];
  std::size_t first = kNone;  // the first frame boundary in this chunk
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (first == kNone && frames.at_boundary()) {
      first = i;
    }
    frames.feed(bytes[i]);
  }
  if (first == kNone && frames.at_boundary()) {
    first = bytes.size();
  }
  if (collecting_) {
    if (!closing_) {
      keep(direction, time, bytes);
    } else if (direction == capture::Direction::kFromDevice) {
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

void CaptureGate::keep(capture::Direction direction, capture::Timestamp time,
                       std::span<const std::uint8_t> bytes) {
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
  if (frames_[index(capture::Direction::kFromDevice)].at_boundary()) {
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

}  // namespace palpa::daemon
