#include "tools/palpactl/run_text.hpp"

#include <cstdio>
#include <iostream>
#include <string>

#include "estimation/estimate_json.hpp"
#include "tools/palpactl/command.hpp"
#include "tools/palpactl/estimate_text.hpp"

namespace palpactl {

bool print_run_result(std::ostream& out, const nlohmann::json& result) {
  if (!result.is_object()) {
    out << "palpactl: the daemon's answer is not a run result: " << result.dump() << "\n";
    return false;
  }
  out << "run " << result.value("run_id", nlohmann::json()).dump() << ": "
      << result.value("status", std::string("?"));
  if (result.contains("reason") && result["reason"].is_string()) {
    out << " (" << result["reason"].get<std::string>() << ")";
  }
  out << "\n";
  if (result.contains("capture") && result["capture"].is_string() &&
      !result["capture"].get<std::string>().empty()) {
    out << "  capture      " << result["capture"].get<std::string>() << "\n";
  }
  auto estimate = palpa::estimation::estimate_from_json(result);
  if (!estimate) {
    out << "  no estimate: " << estimate.error().message << "\n";
  } else {
    print_estimate(out, *estimate);
  }
  if (result.contains("recognition") && result["recognition"].is_object()) {
    print_recognition(out, result["recognition"]);
  }
  return true;
}

void print_recognition(std::ostream& out, const nlohmann::json& r) {
  auto number = [](const nlohmann::json& j, int decimals) {
    if (!j.is_number()) {
      return std::string("?");
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, j.get<double>());
    return std::string(buf);
  };
  out << "  object       ";
  // Read without trusting member types (a null where a bool is expected must not throw).
  const auto unknown = r.find("unknown");
  if (unknown != r.end() && unknown->is_boolean() && unknown->get<bool>()) {
    out << "unknown";
  } else if (r.contains("label") && r["label"].is_string()) {
    out << r["label"].get<std::string>() << " (p "
        << number(r.value("probability", nlohmann::json()), 2) << ")";
  } else {
    out << "?";
  }
  const auto& os = r.value("open_set", nlohmann::json::object());
  if (os.is_object() && os.contains("nearest") && os["nearest"].is_string()) {
    out << ", nearest " << os["nearest"].get<std::string>() << " d2 "
        << number(os.value("distance2", nlohmann::json()), 1) << " (bound "
        << number(os.value("bound2", nlohmann::json()), 1) << ")";
  }
  out << "\n";
  if (r.contains("candidates") && r["candidates"].is_array() && !r["candidates"].empty()) {
    out << "  candidates  ";
    for (const auto& c : r["candidates"]) {
      if (c.is_object() && c.contains("label") && c["label"].is_string()) {
        out << ' ' << c["label"].get<std::string>() << ' '
            << number(c.value("probability", nlohmann::json()), 2);
      }
    }
    out << "\n";
  }
}

int run_exit_code(const nlohmann::json& result) {
  return result.is_object() && result.value("status", std::string()) == "finished" ? kOk : kFailed;
}

}  // namespace palpactl
