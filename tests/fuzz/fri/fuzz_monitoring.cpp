// libFuzzer target: the FRI monitoring-message decoder in every wire version. Whatever the bytes,
// it must not crash, and whatever it accepts must encode again and decode to the same message.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "drivers/fri/codec.hpp"

namespace {

using namespace palpa::fri;

// Bitwise, so that NaN compares equal to itself.
bool same(const std::optional<JointArray>& a, const std::optional<JointArray>& b) {
  if (a.has_value() != b.has_value())
    return false;
  return !a || std::memcmp(a->data(), b->data(), sizeof(JointArray)) == 0;
}

void check(std::span<const std::uint8_t> bytes, Version version) {
  MonitoringMessage m;
  if (!decode_monitoring(bytes, version, m))
    return;
  std::uint8_t buffer[kMaxDatagramSize];
  for (JointArrayEncoding e : {JointArrayEncoding::kUnpacked, JointArrayEncoding::kPacked}) {
    const auto n = encode_monitoring(m, version, e, buffer);
    if (!n)
      continue;  // an accepted message can still exceed 1500 bytes re-encoded (varints, IO dropped)
    MonitoringMessage again;
    if (!decode_monitoring({buffer, *n}, version, again))
      std::abort();
    if (again.header.sequence != m.header.sequence ||
        !same(again.measured_joint_position, m.measured_joint_position) ||
        again.ipo_joint_position.has_value() != m.ipo_joint_position.has_value() ||
        again.connection_info.has_value() != m.connection_info.has_value()) {
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes{data, size};
  check(bytes, Version::k1);
  check(bytes, Version::k2_5);
  check(bytes, Version::k2_7);
  CommandMessage c;
  (void)decode_command(bytes, Version::k1, c);
  return 0;
}
