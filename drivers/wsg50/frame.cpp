#include "drivers/wsg50/frame.hpp"

#include <algorithm>
#include <cassert>

#include "drivers/wsg50/crc.hpp"
#include "palpa/byte_order.hpp"

namespace palpa::wsg50 {

std::string StreamError::message() const {
  const std::string where = "frame id 0x" + [&] {
    static constexpr char kHex[] = "0123456789ABCDEF";
    return std::string{kHex[id >> 4], kHex[id & 0xF]};
  }() + ", length " + std::to_string(length);
  switch (code) {
    case StreamErrc::kBadCrc:
      return "CRC mismatch (" + where + ")";
    case StreamErrc::kOversizeLength:
      return "length above the maximum (" + where + ")";
    case StreamErrc::kTruncated:
      return "stream ended inside a frame (" + std::to_string(length) + " bytes buffered)";
    case StreamErrc::kNotOneFrame:
      return "not exactly one frame";
  }
  return "stream error";
}

void append_frame(std::vector<std::uint8_t>& out, std::uint8_t id,
                  std::span<const std::uint8_t> payload) {
  assert(payload.size() <= kMaxPayloadLimit);
  const std::size_t start = out.size();
  out.reserve(start + payload.size() + kFrameOverhead);
  out.insert(out.end(), kPreambleSize, kPreambleByte);
  out.push_back(id);
  append_le16(out, static_cast<std::uint16_t>(payload.size()));
  out.insert(out.end(), payload.begin(), payload.end());
  const std::uint16_t crc = crc16(std::span(out).subspan(start));
  append_le16(out, crc);
}

std::vector<std::uint8_t> encode_frame(std::uint8_t id, std::span<const std::uint8_t> payload) {
  std::vector<std::uint8_t> out;
  append_frame(out, id, payload);
  return out;
}

Result<Frame, StreamError> decode_frame(std::span<const std::uint8_t> bytes,
                                        std::size_t max_payload) {
  StreamParser parser(max_payload);
  parser.feed(bytes);
  auto r = parser.next();
  if (!r) {
    return fail(StreamError{StreamErrc::kTruncated, 0, bytes.size()});
  }
  if (!r->ok()) {
    return fail(r->error());
  }
  if (parser.buffered() != 0 || parser.stats().skipped_bytes != 0) {
    return fail(StreamError{StreamErrc::kNotOneFrame, r->value().id, r->value().payload.size()});
  }
  return std::move(*r);
}

StreamParser::StreamParser(std::size_t max_payload)
    : max_payload_(std::min(max_payload, kMaxPayloadLimit)) {}

void StreamParser::feed(std::span<const std::uint8_t> bytes) {
  if (pos_ > 0 && pos_ == buffer_.size()) {
    buffer_.clear();
    pos_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

void StreamParser::compact() {
  if (pos_ > 0) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(pos_));
    pos_ = 0;
  }
}

std::optional<Result<Frame, StreamError>> StreamParser::next() {
  for (;;) {
    // Find AA AA AA from pos_.
    const std::size_t size = buffer_.size();
    std::size_t i = pos_;
    std::size_t run = 0;
    while (i < size && run < kPreambleSize) {
      run = buffer_[i] == kPreambleByte ? run + 1 : 0;
      ++i;
    }
    if (run < kPreambleSize) {
      // Keep a trailing partial preamble; everything before it is garbage.
      const std::size_t keep_from = size - run;
      stats_.skipped_bytes += keep_from - pos_;
      pos_ = keep_from;
      compact();
      return std::nullopt;
    }
    const std::size_t start = i - kPreambleSize;
    stats_.skipped_bytes += start - pos_;
    pos_ = start;
    if (size - start < kHeaderSize) {
      compact();
      return std::nullopt;
    }
    const std::uint8_t id = buffer_[start + 3];
    if (id == kPreambleByte) {
      // A fourth AA: no command has id 0xAA, so the preamble starts one byte later (§1.1: receivers
      // sync on three consecutive 0xAA).
      ++stats_.skipped_bytes;
      ++pos_;
      continue;
    }
    const std::size_t length = load_le16(buffer_.data() + start + 4);
    if (length > max_payload_) {
      ++stats_.oversize;
      ++stats_.skipped_bytes;
      ++pos_;
      return Result<Frame, StreamError>(fail(StreamError{StreamErrc::kOversizeLength, id, length}));
    }
    const std::size_t total = length + kFrameOverhead;
    if (size - start < total) {
      compact();
      return std::nullopt;
    }
    const auto whole = std::span(buffer_).subspan(start, total);
    if (crc16(whole) != 0) {  // §1.2.1: residue 0 over a whole frame
      ++stats_.bad_crc;
      ++stats_.skipped_bytes;
      ++pos_;
      return Result<Frame, StreamError>(fail(StreamError{StreamErrc::kBadCrc, id, length}));
    }
    Frame frame;
    frame.id = id;
    frame.payload.assign(whole.begin() + kHeaderSize, whole.end() - 2);
    pos_ = start + total;
    ++stats_.frames;
    return Result<Frame, StreamError>(std::move(frame));
  }
}

std::optional<StreamError> StreamParser::finish() {
  std::optional<StreamError> err;
  const std::size_t left = buffered();
  if (left > 0) {
    StreamError e{StreamErrc::kTruncated, 0, left};
    if (left > 3) {
      e.id = buffer_[pos_ + 3];
    }
    ++stats_.truncated;
    err = e;
  }
  buffer_.clear();
  pos_ = 0;
  return err;
}

void StreamParser::reset() {
  buffer_.clear();
  pos_ = 0;
}

}  // namespace palpa::wsg50
