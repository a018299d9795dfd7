// The exploration's notifications (notifications.hpp).
#include "daemon/exploration/notifications.hpp"

#include <algorithm>

#include "estimation/estimate_json.hpp"

namespace palpa::daemon {

using nlohmann::json;

json progress_json(const explorer::Progress& p, std::optional<std::int64_t> run_id) {
  json j = {{"run_id", run_id ? json(*run_id) : json(nullptr)},
            {"running", p.running},
            {"phase", p.phase ? json(estimation::to_string(*p.phase)) : json(nullptr)},
            {"step", p.step},
            {"steps", p.steps > 0 ? json(p.steps) : json(nullptr)},
            {"fraction", p.fraction},
            {"phase_index", p.phase_index},
            {"phase_count", p.phase_count}};
  json done = json::array();
  for (auto ph : p.completed) {
    done.push_back(estimation::to_string(ph));
  }
  j["completed"] = done;
  if (p.estimate) {
    j["estimate"] = estimation::to_json(*p.estimate);
  }
  return j;
}

void Subscribers::publish(const std::string& method, const json& params) {
  peers_.erase(std::remove_if(peers_.begin(), peers_.end(),
                              [&](const std::weak_ptr<RpcPeer>& w) {
                                auto peer = w.lock();
                                return !peer || !peer->connected() || !peer->notify(method, params);
                              }),
               peers_.end());
}

}  // namespace palpa::daemon
