// The run result JSON (run_result.hpp).
#include "daemon/exploration/run_result.hpp"

#include <string>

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
