// A hand-written protobuf writer for building test messages byte by byte, independent of the codec.
#pragma once

#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <vector>

namespace palpa::fri::test {

class PbWriter {
 public:
  std::vector<std::uint8_t> bytes;

  PbWriter& varint(std::uint64_t v) {
    while (v >= 0x80) {
      bytes.push_back(static_cast<std::uint8_t>(v | 0x80));
      v >>= 7;
    }
    bytes.push_back(static_cast<std::uint8_t>(v));
    return *this;
  }
  PbWriter& key(std::uint32_t field, std::uint32_t wire_type) {
    return varint(field << 3 | wire_type);
  }
  PbWriter& uint_field(std::uint32_t field, std::uint64_t v) { return key(field, 0).varint(v); }
  PbWriter& fixed64(double d) {
    std::uint8_t b[8];
    std::memcpy(b, &d, 8);
    bytes.insert(bytes.end(), b, b + 8);
    return *this;
  }
  PbWriter& double_field(std::uint32_t field, double d) { return key(field, 1).fixed64(d); }
  PbWriter& message(std::uint32_t field, const PbWriter& sub) {
    key(field, 2).varint(sub.bytes.size());
    bytes.insert(bytes.end(), sub.bytes.begin(), sub.bytes.end());
    return *this;
  }
  PbWriter& string_field(std::uint32_t field, const std::string& s) {
    key(field, 2).varint(s.size());
    bytes.insert(bytes.end(), s.begin(), s.end());
    return *this;
  }
  // Repeated doubles as one packed field or as one key per value.
  PbWriter& doubles(std::uint32_t field, std::initializer_list<double> values, bool packed) {
    if (packed) {
      key(field, 2).varint(8 * values.size());
      for (double v : values)
        fixed64(v);
    } else {
      for (double v : values)
        double_field(field, v);
    }
    return *this;
  }
};

inline PbWriter header(std::uint32_t id, std::uint32_t seq, std::uint32_t reflected) {
  PbWriter h;
  h.uint_field(1, id).uint_field(2, seq).uint_field(3, reflected);
  return h;
}

inline PbWriter joint_values(std::initializer_list<double> values, bool packed) {
  PbWriter j;
  j.doubles(1, values, packed);
  return j;
}

}  // namespace palpa::fri::test
