// The exploration's notifications to `subscribe`d connections ("progress", "phase", "run") and the
// progress payload, which is also the base of the `explorer` status section.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "daemon/explorer/explorer.hpp"
#include "daemon/json_rpc.hpp"

namespace palpa::daemon {

// {"run_id", "running", "phase", "step", "fraction", "phase_index", "phase_count", "completed",
// "estimate"?}
nlohmann::json progress_json(const explorer::Progress& progress,
                             std::optional<std::int64_t> run_id);

class Subscribers {
 public:
  void add(std::weak_ptr<RpcPeer> peer) { peers_.push_back(std::move(peer)); }
  // Notifies every connected subscriber; forgets the gone ones and those whose notify failed.
  void publish(const std::string& method, const nlohmann::json& params);

 private:
  std::vector<std::weak_ptr<RpcPeer>> peers_;
};

}  // namespace palpa::daemon
