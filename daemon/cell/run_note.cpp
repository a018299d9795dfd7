#include "daemon/cell/run_note.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>

#include "capture/pcapng.hpp"
#include "estimation/trace.hpp"

namespace palpa::daemon {

using nlohmann::json;

namespace {
constexpr const char* kKey = "palpa_run";
constexpr int kVersion = 1;
constexpr const char* kResultKey = "palpa_result";
constexpr int kResultVersion = 1;
// "path.key", or "key" at the top.
std::string join_path(const std::string& path, const std::string& key) {
  if (path.empty()) {
    return key;
  }
  std::string joined = path;
  joined += '.';
  joined += key;
  return joined;
}

// The first difference between two JSON values below `path`.
std::optional<ResultDifference> first_difference(const std::string& path, const json& a,
                                                 const json& b) {
  if (a.is_object() && b.is_object()) {
    for (const auto& [key, value] : a.items()) {
      const std::string name = join_path(path, key);
      if (!b.contains(key)) {
        return ResultDifference{name, value.dump(), "missing"};
      }
      if (auto d = first_difference(name, value, b[key])) {
        return d;
      }
    }
    for (const auto& [key, value] : b.items()) {
      if (!a.contains(key)) {
        return ResultDifference{join_path(path, key), "missing", value.dump()};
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
    auto phase = p.is_string() ? palpa::phase_from_name(p.get<std::string>()) : std::nullopt;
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
      !f.contains("send_counter") || !f["send_counter"].is_number_unsigned() ||
      !f.contains("state") || !f["state"].is_number_unsigned() || f["state"].get<unsigned>() > 4 ||
      !f.contains("reference") || !f["reference"].is_array() ||
      f["reference"].size() != note.fri.reference.size()) {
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
  if (j.contains("pad") && !j["pad"].is_null()) {
    note.pad = j["pad"].dump();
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
  json j = {
      {kKey, kVersion},
      {"label", note.request.label ? json(*note.request.label) : json(nullptr)},
      {"phases", phases},
      {"clock", note.clock},
      {"quality_low_since", note.quality_low_since ? json(*note.quality_low_since) : json(nullptr)},
      {"fri",
       {{"sequence", note.fri.sequence},
        {"send_counter", note.fri.send_counter},
        {"state", static_cast<unsigned>(note.fri.state)},
        {"reference", reference}}}};
  if (!note.pad.empty()) {
    const json pad = json::parse(note.pad, nullptr, false);
    j["pad"] = pad.is_discarded() ? json(nullptr) : pad;
  }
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
      return fail("packet " + std::to_string(c.packet) +
                  ": palpad run note: " + note.error().message);
    }
    return note;
  }
  return fail(
      "no palpad run note (a pcapng comment {\"palpa_run\": 1, ...}): not a capture palpad "
      "recorded "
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
    return fail("the recorded result is longer than a pcapng option (" +
                std::to_string(text.size()) + " bytes)");
  }
  const auto ns =
      static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count());
  std::vector<std::uint8_t> block;
  capture::pcapng::append_statistics_block(block, capture::pcapng::kNetworkInterface, ns, text);
  std::ofstream out(capture, std::ios::binary | std::ios::app);
  out.write(reinterpret_cast<const char*>(block.data()),
            static_cast<std::streamsize>(block.size()));
  out.flush();
  if (!out) {
    return fail("cannot append the recorded result to " + capture.string());
  }
  return {};
}

Result<std::optional<json>> find_recorded_result(
    const std::vector<capture::Capture::Comment>& comments) {
  std::optional<json> found;
  for (const auto& c : comments) {
    if (!c.statistics) {
      continue;
    }
    json j = json::parse(c.text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains(kResultKey)) {
      continue;
    }
    if (j[kResultKey] != kResultVersion) {
      return fail("a recorded result of another version (" + j[kResultKey].dump() + ")");
    }
    found = std::move(j);  // the last one
  }
  return found;
}

std::optional<ResultDifference> compare_recorded_result(const json& recorded,
                                                        const json& replayed) {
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
