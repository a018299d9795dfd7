// libFuzzer target: the WSG 50 stream parser and the message decoders on arbitrary bytes. The input
// is fed in chunks whose sizes come from the input itself, so split frames are exercised too.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "drivers/wsg50/crc.hpp"
#include "drivers/wsg50/frame.hpp"
#include "drivers/wsg50/messages.hpp"

using namespace palpa::wsg50;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    return 0;
  }
  const std::size_t max_payload = data[0] & 0x01 ? kDefaultMaxPayload : 64;
  StreamParser parser(max_payload);
  std::span<const std::uint8_t> rest(data + 1, size - 1);
  std::size_t chunk = (data[0] >> 1) + 1;
  std::size_t frames = 0;
  while (!rest.empty()) {
    const std::size_t n = std::min(chunk, rest.size());
    parser.feed(rest.first(n));
    rest = rest.subspan(n);
    chunk = chunk * 3 % 61 + 1;
    while (auto r = parser.next()) {
      if (!r->ok()) {
        if (r->error().code == StreamErrc::kOversizeLength && r->error().length <= max_payload) {
          std::abort();  // an accepted length reported as oversize
        }
        continue;
      }
      const Frame& f = r->value();
      if (f.payload.size() > max_payload) {
        std::abort();
      }
      // A frame the parser accepted re-encodes to bytes with CRC residue 0.
      const auto reencoded = encode_frame(f);
      if (crc16(reencoded) != 0 || reencoded.size() != f.payload.size() + kFrameOverhead) {
        std::abort();
      }
      // Decoding is stable: what a decoded message encodes to decodes to the same message (compared
      // as bytes, so NaN fields compare equal; flag bits the protocol does not define are dropped
      // once).
      if (auto q = decode_request(f)) {
        const auto bytes = encode_request(*q);
        auto frame = decode_frame(bytes);
        auto again = frame ? decode_request(*frame) : decode_request(Frame{});
        if (!again || encode_request(*again) != bytes) {
          std::abort();
        }
      }
      if (auto resp = decode_response(f)) {
        const auto bytes = encode_response(*resp);
        auto frame = decode_frame(bytes);
        auto again = frame ? decode_response(*frame) : decode_response(Frame{});
        if (!again || encode_response(*again) != bytes) {
          std::abort();
        }
      }
      ++frames;
    }
    if (parser.buffered() > max_payload + kFrameOverhead + 64) {
      std::abort();  // buffering beyond one frame and one chunk
    }
  }
  (void)parser.finish();
  (void)frames;
  return 0;
}
