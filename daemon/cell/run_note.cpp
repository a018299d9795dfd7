#include "daemon/cell/run_note.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "estimation/trace.hpp"

namespace palpa::daemon {

using nlohmann::json;

namespace {
constexpr const char* kKey = "palpa_run";
constexpr int kVersion = 1;
constexpr const char* kResultKey = "palpa_result";
constexpr int kResultVersion = 1;
// pcapng (draft-ietf-opsawg-pcapng): the interface statistics block and its options.
constexpr std::uint32_t kBlockSectionHeader = 0x0A0D0D0A;
constexpr std::uint32_t kBlockInterfaceStatistics = 5;
constexpr std::uint32_t kByteOrderMagic = 0x1A2B3C4D;
constexpr std::uint16_t kOptEnd = 0;
constexpr std::uint16_t kOptComment = 1;
constexpr std::uint16_t kIsbEndTime = 3;

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) {
    out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
}
void put16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}
std::uint32_t get32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | static_cast<std::uint32_t>(b[at + 1]) << 8 |
         static_cast<std::uint32_t>(b[at + 2]) << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24;
}
std::uint16_t get16(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | b[at + 1] << 8);
}

// The first difference between two JSON values below `path`.
std::optional<ResultDifference> first_difference(const std::string& path, const json& a, const json& b) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [key, value] : a.items()) {
      const std::string name = path.empty() ? key : path + "." + key;
      if (!b.contains(key)) {
        return ResultDifference{name, value.dump(), "missing"};
      }
      if (auto d = first_difference(name, value, b[key])) {
        return d;
      }
    }
    for (const auto& [key, value] : b.items()) {
      if (!a.contains(key)) {
        return ResultDifference{path.empty() ? key : path + "." + key, "missing", value.dump()};
      }
    }
    return std::nullopt;
  }
  if (a.is_array() && b.is_array()) {
    for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
      const std::string name = path + "[" + std::to_string(i) + "]";
      if (i >= b.size()) {
        return ResultDifference{name, a[i].dump(), "missing"};
      }
      if (i >= a.size()) {
        return ResultDifference{name, "missing", b[i].dump()};
      }
      if (auto d = first_difference(name, a[i], b[i])) {
        return d;
      }
    }
    return std::nullopt;
  }
  if (a != b) {
    return ResultDifference{path, a.dump(), b.dump()};
  }
  return std::nullopt;
}

std::optional<estimation::Phase> phase_named(const std::string& name) {
  for (auto p : {estimation::Phase::kPadCalibration, estimation::Phase::kContact, estimation::Phase::kRotate,
                 estimation::Phase::kSqueeze, estimation::Phase::kSlide}) {
    if (name == estimation::to_string(p)) {
      return p;
    }
  }
  return std::nullopt;
}

Result<RunNote> parse(const json& j) {
  RunNote note;
  if (!j.is_object() || !j.contains(kKey) || j[kKey] != kVersion) {
    return fail("not a palpad run note of version 1");
  }
  if (j.contains("label") && j["label"].is_string()) {
    note.request.label = j["label"].get<std::string>();
  } else if (j.contains("label") && !j["label"].is_null()) {
    return fail("label is neither a string nor null");
  }
  if (!j.contains("phases") || !j["phases"].is_array()) {
    return fail("phases must be an array");
  }
  for (const auto& p : j["phases"]) {
    auto phase = p.is_string() ? phase_named(p.get<std::string>()) : std::nullopt;
    if (!phase) {
      return fail("unknown phase " + p.dump());
    }
    note.request.phases.push_back(*phase);
  }
  if (!j.contains("clock") || !j["clock"].is_number() || !std::isfinite(j["clock"].get<double>())) {
    return fail("clock must be a finite number");
  }
  note.clock = j["clock"].get<double>();
  if (j.contains("quality_low_since") && j["quality_low_since"].is_number()) {
    note.quality_low_since = j["quality_low_since"].get<double>();
  }
  const json& f = j.contains("fri") ? j["fri"] : json();
  if (!f.is_object() || !f.contains("sequence") || !f["sequence"].is_number_unsigned() ||
      !f.contains("send_counter") || !f["send_counter"].is_number_unsigned() || !f.contains("state") ||
      !f["state"].is_number_unsigned() || f["state"].get<unsigned>() > 4 || !f.contains("reference") ||
      !f["reference"].is_array() || f["reference"].size() != note.fri.reference.size()) {
    return fail("fri must hold sequence, send_counter, state (0..4) and a reference of 7 joints");
  }
  note.fri.sequence = f["sequence"].get<std::uint32_t>();
  note.fri.send_counter = f["send_counter"].get<std::uint32_t>();
  note.fri.state = static_cast<fri::SessionState>(f["state"].get<unsigned>());
  for (std::size_t i = 0; i < note.fri.reference.size(); ++i) {
    if (!f["reference"][i].is_number()) {
      return fail("fri.reference holds a non-number");
    }
    note.fri.reference[i] = f["reference"][i].get<double>();
  }
  return note;
}

}  // namespace

std::string to_comment(const RunNote& note) {
  json phases = json::array();
  for (auto p : note.request.phases) {
    phases.push_back(estimation::to_string(p));
  }
  json reference = json::array();
  for (double q : note.fri.reference) {
    reference.push_back(q);
  }
  // nlohmann writes doubles so that they read back to the same bits.
  json j = {{kKey, kVersion},
            {"label", note.request.label ? json(*note.request.label) : json(nullptr)},
            {"phases", phases},
            {"clock", note.clock},
            {"quality_low_since", note.quality_low_since ? json(*note.quality_low_since) : json(nullptr)},
            {"fri",
             {{"sequence", note.fri.sequence},
              {"send_counter", note.fri.send_counter},
              {"state", static_cast<unsigned>(note.fri.state)},
              {"reference", reference}}}};
  return j.dump();
}

Result<RunNote> find_run_note(const std::vector<capture::Capture::Comment>& comments) {
  for (const auto& c : comments) {
    json j = json::parse(c.text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains(kKey)) {
      continue;  // someone else's comment (Wireshark lets anyone add one)
    }
    auto note = parse(j);
    if (!note) {
      return fail("packet " + std::to_string(c.packet) + ": palpad run note: " + note.error().message);
    }
    return note;
  }
  return fail("no palpad run note (a pcapng comment {\"palpa_run\": 1, ...}): not a capture palpad recorded "
              "of a run");
}

json recorded_result(const std::string& status, const std::optional<std::string>& reason,
                     const std::optional<std::string>& label, const json& estimate) {
  json out = {{kResultKey, kResultVersion},
              {"status", status},
              {"reason", reason ? json(*reason) : json(nullptr)},
              {"label", label ? json(*label) : json(nullptr)}};
  if (estimate.is_object()) {
    for (const auto& [key, value] : estimate.items()) {
      if (key != "trace" && !out.contains(key)) {
        out[key] = value;
      }
    }
  }
  return out;
}

Status append_recorded_result(const std::filesystem::path& capture, const json& result) {
  const std::string text = result.dump();
  if (text.size() > 0xFFFF) {
    return fail("the recorded result is longer than a pcapng option (" + std::to_string(text.size()) + " bytes)");
  }
  const auto ns = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
  std::vector<std::uint8_t> options;
  put16(options, kOptComment);
  put16(options, static_cast<std::uint16_t>(text.size()));
  options.insert(options.end(), text.begin(), text.end());
  options.resize((options.size() + 3) / 4 * 4, 0);
  put16(options, kIsbEndTime);
  put16(options, 8);
  put32(options, static_cast<std::uint32_t>(ns >> 32));
  put32(options, static_cast<std::uint32_t>(ns));
  put16(options, kOptEnd);
  put16(options, 0);
  std::vector<std::uint8_t> block;
  const auto length = static_cast<std::uint32_t>(4 * 5 + options.size() + 4);
  put32(block, kBlockInterfaceStatistics);
  put32(block, length);
  put32(block, 0);  // the network interface (palpa's first); the times are its nanoseconds
  put32(block, static_cast<std::uint32_t>(ns >> 32));
  put32(block, static_cast<std::uint32_t>(ns));
  block.insert(block.end(), options.begin(), options.end());
  put32(block, length);
  std::ofstream out(capture, std::ios::binary | std::ios::app);
  out.write(reinterpret_cast<const char*>(block.data()), static_cast<std::streamsize>(block.size()));
  out.flush();
  if (!out) {
    return fail("cannot append the recorded result to " + capture.string());
  }
  return {};
}

Result<std::optional<json>> find_recorded_result(const std::filesystem::path& capture) {
  std::ifstream in(capture, std::ios::binary);
  if (!in) {
    return fail("cannot open " + capture.string());
  }
  const std::vector<std::uint8_t> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::optional<json> found;
  std::size_t at = 0;
  // Blocks of a little-endian pcapng file; anything else (classic pcap, the other byte order) holds
  // no result palpad wrote.
  if (b.size() < 12 || get32(b, 0) != kBlockSectionHeader || get32(b, 8) != kByteOrderMagic) {
    return found;
  }
  while (at + 12 <= b.size()) {
    const std::uint32_t type = get32(b, at);
    const std::uint32_t length = get32(b, at + 4);
    if (length < 12 || length % 4 != 0 || at + length > b.size()) {
      break;  // the reader that loaded the capture has reported what is wrong
    }
    if (type == kBlockInterfaceStatistics && length >= 24) {
      for (std::size_t o = at + 20; o + 4 <= at + length - 4;) {
        const std::uint16_t code = get16(b, o);
        const std::uint16_t size = get16(b, o + 2);
        if (code == kOptEnd || o + 4 + size > at + length - 4) {
          break;
        }
        if (code == kOptComment) {
          json j = json::parse(b.begin() + static_cast<std::ptrdiff_t>(o + 4),
                               b.begin() + static_cast<std::ptrdiff_t>(o + 4 + size), nullptr, false);
          if (!j.is_discarded() && j.is_object() && j.contains(kResultKey)) {
            if (j[kResultKey] != kResultVersion) {
              return fail("capture " + capture.string() + ": a recorded result of another version (" +
                          j[kResultKey].dump() + ")");
            }
            found = std::move(j);
          }
        }
        o += 4 + (static_cast<std::size_t>(size) + 3) / 4 * 4;
      }
    }
    at += length;
  }
  return found;
}

std::optional<ResultDifference> compare_recorded_result(const json& recorded, const json& replayed) {
  for (const auto& [key, value] : recorded.items()) {
    if (key == kResultKey) {
      continue;
    }
    if (!replayed.is_object() || !replayed.contains(key)) {
      return ResultDifference{key, value.dump(), "missing"};
    }
    if (auto d = first_difference(key, value, replayed[key])) {
      return d;
    }
  }
  return std::nullopt;
}

}  // namespace palpa::daemon
