#include "daemon/cell/run_note.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

#include "estimation/trace.hpp"

namespace palpa::daemon {

using nlohmann::json;

namespace {
constexpr const char* kKey = "palpa_run";
constexpr int kVersion = 1;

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

}  // namespace palpa::daemon
