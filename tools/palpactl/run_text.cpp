#include "tools/palpactl/run_text.hpp"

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
    return true;
  }
  print_estimate(out, *estimate);
  return true;
}

int run_exit_code(const nlohmann::json& result) {
  return result.is_object() && result.value("status", std::string()) == "finished" ? kOk : kFailed;
}

}  // namespace palpactl
