#include "daemon/cell/cell.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <utility>

#include "capture/link_end.hpp"
#include "drivers/fri/stats_json.hpp"
#include "drivers/tactile/calibration.hpp"
#include "drivers/tactile/link.hpp"
#include "drivers/tactile/logic_filter.hpp"

namespace palpa::daemon {

using nlohmann::json;

Cell::Cell(asio::io_context& io, const Config& config, fri::ExplorerHook& hook)
    : io_(io), config_(config) {
  build(std::nullopt, hook);
}

Cell::Cell(asio::io_context& io, const Config& config, fri::ExplorerHook& hook,
           transport::ReplaySet replay)
    : io_(io), config_(config) {
  build(std::move(replay), hook);
}

void Cell::build(std::optional<transport::ReplaySet> replay, fri::ExplorerHook& hook) {
  replay_ = std::move(replay);
  steady_to_system_ = std::chrono::system_clock::now().time_since_epoch() -
                      std::chrono::duration_cast<std::chrono::system_clock::duration>(
                          std::chrono::steady_clock::now().time_since_epoch());
  try {
    pacer_ = std::make_unique<CyclePacer>(
        io_, hook,
        CyclePacer::cycles_per_request(tactile::LockstepOptions{}.rate,
                                       static_cast<std::uint32_t>(config_.fri.send_period_ms)));
    arm_ = std::make_unique<fri::ClientSession>(io_, fri_client_config(config_), *pacer_);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("fri: ") + e.what());
  }
  arm_->set_tap(this);
  if (!replay_) {
    // A replay hands the FRI session its datagrams in the capture's order itself.
    arm_->set_read_first(this);
  }
  std::shared_ptr<transport::ByteTransport> gripper_replay;
  if (replay_) {
    // Never the configured device in a replay: without a replayed stream the session would open it
    // and command the real gripper.
    gripper_replay = replay_->stream(capture::Device::kWsg50);
    if (!gripper_replay) {
      throw ConfigError("gripper: transport " + std::string(to_string(config_.gripper.transport)) +
                        " has no replayed stream (the replay's links do not list the WSG 50)");
    }
  }
  gripper_ = std::make_unique<wsg50::Session>(io_, gripper_session_config(config_), gripper_replay);
  if (std::any_of(config_.fingers.begin(), config_.fingers.end(), [](const FingerConfig& f) {
        return f.transport == FingerTransport::kWsgScript;
      })) {
    // The script's frames on the FRI cycle too, at the script's rate (cycle_pacer.hpp).
    pacer_->attach_script(*gripper_, CyclePacer::cycles_per_request(
                                         wsg50::kScriptFrameRate,
                                         static_cast<std::uint32_t>(config_.fri.send_period_ms)));
  }
  gripper_->set_tap([this](transport::Direction d, std::span<const std::uint8_t> bytes,
                           transport::Clock::time_point when) {
    if (d == transport::Direction::kReceived) {
      ++gripper_reads_;
    }
    gated(gripper_gate_,
          d == transport::Direction::kSent ? capture::Direction::kToDevice
                                           : capture::Direction::kFromDevice,
          when, bytes);
  });
  gripper_->set_end_tap([this](const error_code& ec, transport::Clock::time_point when) {
    record_end(capture::Device::kWsg50, capture::link_end_of(ec), when);
  });

  for (std::size_t i = 0; i < fingers_.size(); ++i) {
    const FingerConfig& f = config_.fingers[i];
    tactile::FingerOptions options;
    options.name = f.name;
    options.fault_after = std::chrono::milliseconds(f.fault_time_ms);
    if (f.transport == FingerTransport::kWsgScript) {
      // ~50 frames per second through the gripper's script, not 500: the logic filter's
      // per-frame threshold scaled to keep its volts per second (logic_filter.hpp).
      options.pipeline.filter_threshold =
          tactile::LogicFilter::threshold_for_rate(wsg50::kScriptFrameRate);
    }
    // A replay's fingers measure silence and deadlines on the capture's time (docs/capture.md).
    std::function<tactile::Clock::time_point()> replay_clock;
    if (replay_) {
      replay_clock = [r = *replay_] {
        return tactile::Clock::time_point(std::chrono::duration_cast<tactile::Clock::duration>(
            r.exchange_time().time_since_epoch()));
      };
      options.clock = replay_clock;
    }
    fingers_[i] = tactile::TactileFinger::create(io_, load_finger_calibration(f, i), options);
    const auto device = i == 0 ? capture::Device::kFinger1 : capture::Device::kFinger2;
    std::unique_ptr<tactile::FingerLink> link;
    switch (f.transport) {
      case FingerTransport::kSerial: {
        if (replay_) {
          link = replay_->finger_link(device);
          break;
        }
        transport::SerialLineOptions s;
        s.device = f.device;
        s.baud = f.baud;
        link = std::make_unique<tactile::SerialFingerLink>(io_, s);
        break;
      }
      case FingerTransport::kTcp:
        link = replay_ ? replay_->finger_link(device)
                       : std::make_unique<tactile::TcpFingerLink>(io_, f.host, f.port);
        break;
      case FingerTransport::kWsgScript:
        break;
    }
    if (link) {
      tactile::LockstepOptions lockstep;
      lockstep.frame_deadline = std::chrono::milliseconds(f.timeout_ms);
      lockstep.clock = replay_clock;
      lockstep_[i] = tactile::LockstepSession::create(io_, fingers_[i], std::move(link), lockstep);
      pacer_->attach(i, lockstep_[i]);
      lockstep_[i]->set_end_tap(
          [this, device](const error_code& ec, tactile::Clock::time_point when) {
            record_end(device, capture::link_end_of(ec), when);
          });
      lockstep_[i]->set_tap([this, i](tactile::TapDirection d, std::span<const std::uint8_t> bytes,
                                      tactile::Clock::time_point when) {
        gated(finger_gates_[i],
              d == tactile::TapDirection::kToFinger ? capture::Direction::kToDevice
                                                    : capture::Direction::kFromDevice,
              when, bytes);
        // The request whose answer is the first frame of the run's bias (and of its capture).
        if (finger_gates_[i].take_request_started()) {
          fingers_[i]->request_bias();
          bias_pending_[i] = false;
        }
      });
    }
  }
  if (replay_) {
    replay_->on_step([this] {
      for (const auto& finger : fingers_) {
        finger->tick();
      }
    });
  }
  gripper_->on_state([this](const wsg50::GripperState& state, wsg50::StateChange change) {
    if (change == wsg50::StateChange::kLimits) {
      log_gripper_limits(state);
      return;
    }
    if (change != wsg50::StateChange::kConnection) {
      return;
    }
    if (state.connection != wsg50::ConnectionState::kConnected) {
      gripper_homed_ = false;
      gripper_gate_.connection_lost();
      return;
    }
    if (gripper_homing_) {
      return;
    }
    spdlog::info("gripper: connected, homing");
    home_gripper({});
  });
  // Fingers on the gripper's finger ports arrive inside its 0xB0 responses (protocols.md §1.8).
  gripper_->on_tactile([this](int port,
                              std::span<const std::uint8_t, wsg50::kTactileFrameSize> frame,
                              wsg50::Timestamp received) {
    for (std::size_t i = 0; i < fingers_.size(); ++i) {
      if (config_.fingers[i].transport == FingerTransport::kWsgScript &&
          config_.fingers[i].script_finger == port) {
        fingers_[i]->accept_frame(frame, received);
      }
    }
  });
}

Cell::~Cell() {
  stop();
}

const std::string& Cell::finger_name(std::size_t index) const {
  return config_.fingers[index].name;
}

Status Cell::start() {
  if (started_) {
    return {};
  }
  if (replay_) {
    // No socket: the replay delivers the monitoring datagrams and takes the answers.
    replay_->attach_fri(*arm_);
  }
  if (arm_->guard().monitor_only()) {
    spdlog::warn(
        "fri: no fri.controller_address configured: monitoring only, the robot is never commanded");
  }
  try {
    if (!replay_) {
      arm_->start();
    }
  } catch (const boost::system::system_error& e) {
    return fail("fri: cannot bind " + config_.fri.local_address + ":" +
                std::to_string(config_.fri.port) + ": " + e.code().message());
  }
  gripper_->start();
  for (std::size_t i = 0; i < fingers_.size(); ++i) {
    if (lockstep_[i]) {
      lockstep_[i]->start();
    } else {
      fingers_[i]->start();
    }
  }
  started_ = true;
  spdlog::info("cell: FRI on {}:{}, gripper {}, fingers {} and {}", config_.fri.local_address,
               config_.fri.port, config_.gripper.host, config_.fingers[0].name,
               config_.fingers[1].name);
  return {};
}

void Cell::stop() {
  if (!started_) {
    return;
  }
  started_ = false;
  set_recorder(nullptr);
  if (replay_) {
    // The sessions' goodbyes (the WSG 50's disconnect, §1.11) were not recorded.
    replay_->close();
    replay_->on_step(nullptr);
  }
  arm_->stop();
  for (std::size_t i = 0; i < fingers_.size(); ++i) {
    if (lockstep_[i]) {
      lockstep_[i]->stop();
    } else {
      fingers_[i]->stop();
    }
  }
  gripper_->shutdown();
}

void Cell::set_recorder(capture::Recorder* recorder) {
  if (recorder == nullptr) {
    if (replay_) {
      replay_->recording_ended();  // where the recorded run's capture was closed
    }
    recorder_.store(nullptr);
    end_after_answer_ = false;
    gripper_gate_.disarm();
    for (capture::CaptureGate& g : finger_gates_) {
      g.disarm();
    }
    return;
  }
  // The prologues first, in time order across the devices, then the run.
  std::vector<std::pair<const capture::CaptureGate*, const capture::CaptureGate::Entry*>> prologue;
  for (const capture::CaptureGate* g : {&gripper_gate_, &finger_gates_[0], &finger_gates_[1]}) {
    if (g->prologue_overflowed()) {
      spdlog::warn(
          "capture: the {} connection prologue exceeded {} bytes; a replay of this run will "
          "diverge",
          capture::to_string(g->device()), capture::CaptureGate::kPrologueBytes);
    }
    for (const capture::CaptureGate::Entry& e : g->prologue()) {
      prologue.emplace_back(g, &e);
    }
  }
  std::stable_sort(prologue.begin(), prologue.end(),
                   [](const auto& a, const auto& b) { return a.second->time < b.second->time; });
  for (const auto& [g, e] : prologue) {
    recorder->record(g->device(), e->direction, e->time, g->bytes(*e));
  }
  gripper_gate_.arm();
  for (capture::CaptureGate& g : finger_gates_) {
    g.arm();
  }
  recorder_.store(recorder);
}

void Cell::restart_biases() {
  for (std::size_t i = 0; i < fingers_.size(); ++i) {
    if (lockstep_[i]) {
      bias_pending_[i] = true;
      finger_gates_[i].arm_request();
    } else {
      fingers_[i]->request_bias();
      bias_pending_[i] = false;
    }
  }
}

bool Cell::bias_fresh(std::size_t index) const {
  const tactile::BiasRemover& bias = fingers_[index]->pipeline().bias();
  return !bias_pending_[index] && bias.ready() && !bias.collecting();
}

capture::Timestamp Cell::wall(std::chrono::steady_clock::time_point when) const noexcept {
  return capture::Timestamp(std::chrono::duration_cast<std::chrono::nanoseconds>(
      when.time_since_epoch() + steady_to_system_));
}

void Cell::gated(capture::CaptureGate& gate, capture::Direction direction,
                 std::chrono::steady_clock::time_point when,
                 std::span<const std::uint8_t> bytes) noexcept {
  const std::span<const std::uint8_t> run = gate.observe(direction, wall(when), bytes);
  if (!run.empty()) {
    record(gate.device(), direction, when, run);
  }
}

void Cell::record(capture::Device device, capture::Direction direction,
                  std::chrono::steady_clock::time_point when,
                  std::span<const std::uint8_t> bytes) noexcept {
  capture::Recorder* recorder = recorder_.load(std::memory_order_acquire);
  if (recorder == nullptr) {
    return;
  }
  recorder->record(device, direction, wall(when), bytes);
}

void Cell::record_end(capture::Device device, capture::LinkEnd end,
                      std::chrono::steady_clock::time_point when) noexcept {
  capture::Recorder* recorder = recorder_.load(std::memory_order_acquire);
  if (recorder == nullptr || end == capture::LinkEnd::kNone) {
    return;
  }
  recorder->record_end(device, capture::Direction::kFromDevice, wall(when), end);
}

void Cell::datagram(bool sent, std::span<const std::uint8_t> bytes,
                    std::chrono::steady_clock::time_point when) noexcept {
  record(capture::Device::kFri,
         sent ? capture::Direction::kToDevice : capture::Direction::kFromDevice, when, bytes);
  if (sent && end_after_answer_) {
    end_after_answer_ = false;
    set_recorder(nullptr);
  }
}

bool Cell::waiting() noexcept {
  if (gripper_->input_waiting()) {
    return true;
  }
  return std::any_of(lockstep_.begin(), lockstep_.end(),
                     [](const auto& session) { return session && session->bytes_waiting() > 0; });
}

json Cell::arm_status() const {
  const auto& s = arm_->stats();
  json j = fri::to_json(s);
  const char* state = "waiting";
  switch (s.session_state) {
    case fri::SessionState::kIdle:
      state = s.datagrams == 0 ? "waiting" : "idle";
      break;
    case fri::SessionState::kMonitoringWait:
    case fri::SessionState::kMonitoringReady:
      state = "monitoring";
      break;
    case fri::SessionState::kCommandingWait:
    case fri::SessionState::kCommandingActive:
      state = "commanding";
      break;
  }
  j["state"] = state;
  j["local"] = config_.fri.local_address + ":" + std::to_string(config_.fri.port);
  if (s.guard_stop != fri::GuardStop::kNone) {
    j["guard_stop"] = fri::to_string(s.guard_stop);
    j["guard_stop_detail"] = fri::describe(s.guard_stop_detail);
  }
  if (s.monitor_only) {
    j["monitor_only"] = "no fri.controller_address: monitoring only, never commands";
  }
  return j;
}

namespace {

// The configuration key a limits fault is about (wsg50::LimitItem).
std::string_view limit_key(wsg50::LimitItem item) {
  switch (item) {
    case wsg50::LimitItem::kForceLimit:
      return "gripper.force_limit";
    case wsg50::LimitItem::kSoftLimitMinus:
      return "gripper.soft_limit_minus";
    case wsg50::LimitItem::kSoftLimitPlus:
      return "gripper.soft_limit_plus";
    case wsg50::LimitItem::kNone:
      break;
  }
  return "gripper";
}

std::string limits_fault_text(const wsg50::GripperState& s) {
  return std::string(limit_key(s.limits_fault_item)) + ": " + s.limits_fault;
}

}  // namespace

bool Cell::gripper_ready() const {
  const wsg50::LimitsState limits = gripper_->state().limits;
  return gripper_homed_ &&
         (limits == wsg50::LimitsState::kVerified || limits == wsg50::LimitsState::kNotConfigured);
}

void Cell::log_gripper_limits(const wsg50::GripperState& s) {
  if (s.limits == wsg50::LimitsState::kFault) {
    spdlog::error("gripper: limits fault, the gripper is not used for a run: {}",
                  limits_fault_text(s));
  } else if (s.limits == wsg50::LimitsState::kVerified) {
    spdlog::info("gripper: force limit {} N{} set and read back", s.force_limit.value_or(0.0),
                 s.soft_limits ? fmt::format(", soft limits {} m / {} m", s.soft_limits->first,
                                             s.soft_limits->second)
                               : std::string());
  }
}

void Cell::home_gripper(std::function<void(Status)> done) {
  gripper_homing_ = true;
  gripper_->homing([this, done = std::move(done)](const wsg50::GripperResult<void>& r) {
    gripper_homing_ = false;
    if (r) {
      gripper_homed_ = true;
      gripper_gate_.session_ready();
      homing_error_.clear();
      spdlog::info("gripper: homed");
    } else {
      homing_error_ = r.error().describe();
      spdlog::error("gripper: homing failed: {}", homing_error_);
    }
    if (done) {
      done(r ? Status{} : Status(fail("gripper: homing failed: " + homing_error_)));
    }
  });
}

void Cell::acknowledge_gripper_fault(std::function<void(Status)> done) {
  gripper_->acknowledge_fast_stop(
      [this, done = std::move(done)](const wsg50::GripperResult<void>& r) mutable {
        if (!r) {
          done(fail("gripper: the FAST STOP acknowledgement was refused: " + r.error().describe()));
          return;
        }
        spdlog::warn("gripper: FAST STOP / fault acknowledged");
        if (gripper_homed_ || gripper_homing_) {
          done({});
          return;
        }
        spdlog::info("gripper: homing after the acknowledgement");
        home_gripper(std::move(done));
      });
}

json Cell::gripper_status() const {
  const wsg50::GripperState& s = gripper_->state();
  std::string state(wsg50::connection_state_name(s.connection));
  if (s.connection == wsg50::ConnectionState::kConnected) {
    if (s.limits == wsg50::LimitsState::kFault) {
      state = "limits fault: " + limits_fault_text(s);  // explore's refusal quotes it
    } else if (!gripper_homed_) {
      state = gripper_homing_ ? "homing" : "not homed";
    } else if (s.limits == wsg50::LimitsState::kPending) {
      state = "verifying limits";
    }
  }
  json j = {{"state", state},
            {"homed", gripper_homed_},
            {"connects", s.connects},
            {"fast_stop", s.fast_stop},
            {"limits", std::string(wsg50::limits_state_name(s.limits))},
            {"force_clamps", s.force_clamps}};
  if (s.force_limit) {
    j["force_limit"] = *s.force_limit;
  }
  if (s.soft_limits) {
    j["soft_limits"] = {s.soft_limits->first, s.soft_limits->second};
  }
  if (s.limits == wsg50::LimitsState::kFault) {
    j["limits_fault"] = limits_fault_text(s);
  }
  if (s.width.sequence > 0) {
    j["width"] = s.width.value;
  }
  if (s.force.sequence > 0) {
    j["force"] = s.force.value;
  }
  if (s.speed.sequence > 0) {
    j["speed"] = s.speed.value;
  }
  if (!s.last_fault.empty()) {
    j["last_fault"] = s.last_fault;
  }
  if (!homing_error_.empty()) {
    j["homing_error"] = homing_error_;
  }
  return j;
}

json Cell::finger_status(std::size_t index) const {
  const tactile::TactileFinger& f = *fingers_[index];
  const tactile::FingerStats& s = f.stats();
  json j = {{"state", tactile::to_string(f.state())},
            {"transport", std::string(to_string(config_.fingers[index].transport))},
            {"rate", s.rate},
            {"frames", s.frames},
            {"timeouts", s.timeouts},
            {"bad_frames", s.bad_frames},
            {"glitches", s.glitches},
            {"faults", s.faults}};
  if (lockstep_[index]) {
    j["link"] = lockstep_[index]->link().describe();
  }
  if (!f.fault_reason().empty()) {
    j["fault"] = f.fault_reason();
  }
  if (f.latest().valid) {
    const auto& w = f.latest().sample.wrench;
    j["wrench"] = {w[0], w[1], w[2], w[3], w[4], w[5]};
  }
  return j;
}

}  // namespace palpa::daemon
