// The exploration's socket methods and status sections (rpc_methods.hpp).
#include "daemon/exploration/rpc_methods.hpp"

#include <sstream>

#include "daemon/exploration/rpc_params.hpp"
#include "daemon/exploration/run_controller.hpp"
#include "daemon/exploration/run_result.hpp"

namespace palpa::daemon {

using nlohmann::json;

namespace {

RpcResult list_runs(store::Store& store) {
  auto runs = store.list_runs();
  if (!runs) {
    return fail(operation_failed("runs: store: " + runs.error().message));
  }
  json list = json::array();
  for (const auto& r : *runs) {
    list.push_back({{"run_id", r.id},
                    {"label", r.label ? json(*r.label) : json(nullptr)},
                    {"started", r.started},
                    {"ended", r.ended ? json(*r.ended) : json(nullptr)},
                    {"status", store::to_string(r.status)},
                    {"reason", r.reason ? json(*r.reason) : json(nullptr)},
                    {"samples", r.samples},
                    {"events", r.events},
                    {"capture", r.capture_path.empty() ? json(nullptr) : json(r.capture_path)}});
  }
  return json{{"runs", list}};
}

RpcResult stored_run(store::Store& store, std::int64_t id) {
  auto info = store.get_run(id);
  if (!info) {
    return fail(operation_failed("run " + std::to_string(id) + ": " + info.error().message));
  }
  json estimate = json::object();
  if (info->estimate_json) {
    estimate = json::parse(*info->estimate_json, nullptr, false);
    if (estimate.is_discarded()) {
      estimate = json::object();
    }
  }
  return run_result_json(*info, estimate);
}

RpcResult exported_trace(store::Store& store, std::int64_t id) {
  std::ostringstream out;
  if (auto s = store.export_trace(id, out); !s) {
    return fail(operation_failed("export " + std::to_string(id) + ": " + s.error().message));
  }
  return json{{"run_id", id}, {"trace", out.str()}};
}

}  // namespace

void register_exploration_methods(App& app, RunController& runs) {
  MethodRegistry& m = app.methods();
  m.register_async_method("explore",
                          [&runs](const json& params, const CallContext&, Responder respond) {
                            auto request = parse_explore_params(params);
                            if (!request) {
                              respond(fail(request.error()));
                              return;
                            }
                            runs.explore(*request, std::move(respond));
                          });
  m.register_async_method("calibrate_pad",
                          [&runs](const json& params, const CallContext&, Responder respond) {
                            if (auto ok = expect_no_params("calibrate_pad", params); !ok) {
                              respond(fail(ok.error()));
                              return;
                            }
                            explorer::ExploreRequest request;
                            request.phases = {estimation::Phase::kPadCalibration};
                            runs.explore(request, std::move(respond));
                          });
  m.register_async_method("ack_fault",
                          [&runs](const json& params, const CallContext& ctx, Responder respond) {
                            auto release = parse_ack_fault_params(params);
                            if (!release) {
                              respond(fail(release.error()));
                              return;
                            }
                            runs.acknowledge_gripper_fault(*release, ctx, std::move(respond));
                          });
  m.register_method("abort", [&runs](const json& params, const CallContext& ctx) -> RpcResult {
    auto reason = parse_abort_params(params);
    if (!reason) {
      return fail(reason.error());
    }
    return runs.abort(std::move(*reason), ctx);
  });
  m.register_method("subscribe", [&runs](const json& params, const CallContext& ctx) -> RpcResult {
    if (auto ok = expect_no_params("subscribe", params); !ok) {
      return fail(ok.error());
    }
    if (!ctx.peer) {
      return fail(operation_failed("subscribe: only over a connection"));
    }
    runs.subscribe(ctx.peer);
    return json{{"subscribed", true}, {"notifications", {"progress", "phase", "run"}}};
  });
  // The store's reads (a whole run's trace is megabytes of text) are done on the worker, not on
  // the thread that answers FRI: `palpactl export` during a run must not make it late.
  m.register_async_method("runs",
                          [&runs](const json& params, const CallContext&, Responder respond) {
                            if (auto ok = expect_no_params("runs", params); !ok) {
                              respond(fail(ok.error()));
                              return;
                            }
                            runs.answer_from_worker(std::move(respond), list_runs);
                          });
  m.register_async_method(
      "run", [&runs](const json& params, const CallContext&, Responder respond) {
        auto id = parse_run_id_params("run", params);
        if (!id) {
          respond(fail(id.error()));
          return;
        }
        runs.answer_from_worker(std::move(respond),
                                [id = *id](store::Store& s) { return stored_run(s, id); });
      });
  m.register_async_method("recognize",
                          [&runs](const json& params, const CallContext&, Responder respond) {
                            auto id = parse_recognize_params(params);
                            if (!id) {
                              respond(fail(id.error()));
                              return;
                            }
                            runs.recognize(*id, std::move(respond));
                          });
  m.register_async_method(
      "export", [&runs](const json& params, const CallContext&, Responder respond) {
        auto id = parse_run_id_params("export", params);
        if (!id) {
          respond(fail(id.error()));
          return;
        }
        runs.answer_from_worker(std::move(respond),
                                [id = *id](store::Store& s) { return exported_trace(s, id); });
      });

  StatusBoard& board = app.status_board();
  board.set_section("phase", [&runs] {
    const explorer::Progress p = runs.explorer().progress();
    return p.phase ? json(estimation::to_string(*p.phase))
                   : json(runs.state().run_id() ? "starting" : "idle");
  });
  board.set_section("explorer", [&runs] { return runs.explorer_status(); });
  Cell& cell = runs.cell();
  board.set_device("arm", [&cell] { return cell.arm_status(); });
  board.set_device("gripper", [&cell] { return cell.gripper_status(); });
  board.set_device(cell.finger_name(0), [&cell] { return cell.finger_status(0); });
  board.set_device(cell.finger_name(1), [&cell] { return cell.finger_status(1); });
}

}  // namespace palpa::daemon
