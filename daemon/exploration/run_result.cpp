// The run result JSON (run_result.hpp).
#include "daemon/exploration/run_result.hpp"

#include <string>

#include "palpa/sha256.hpp"

namespace palpa::daemon {

using nlohmann::json;

json run_result_json(const store::RunInfo& run, const json& estimate) {
  json out = estimate.is_object() ? estimate : json::object();
  out["trace"] = "run " + std::to_string(run.id);
  out["run_id"] = run.id;
  out["label"] = run.label ? json(*run.label) : json(nullptr);
  out["status"] = store::to_string(run.status);
  out["reason"] = run.reason ? json(*run.reason) : json(nullptr);
  out["capture"] = run.capture_path.empty() ? json(nullptr) : json(run.capture_path);
  out["started"] = run.started;
  out["ended"] = run.ended ? json(*run.ended) : json(nullptr);
  // The configuration the run used is in the store; the answer names it by its SHA-256 (the
  // text as stored, docs/store.md), so that runs made with the same one can be told at a glance.
  out["configuration_digest"] =
      run.configuration.empty() ? json(nullptr) : json(sha256_hex(run.configuration));
  for (const char* key : {"mass", "com", "pad", "stiffness", "friction"}) {
    if (!out.contains(key)) {
      out[key] = nullptr;
    }
  }
  if (!out.contains("warnings")) {
    out["warnings"] = json::array();
  }
  out["recognition"] = nullptr;
  if (run.recognition_json) {
    json r = json::parse(*run.recognition_json, nullptr, false);
    if (r.is_object()) {
      out["recognition"] = std::move(r);
    }
  }
  return out;
}

}  // namespace palpa::daemon
