// The WSG 50 session (session.hpp). Longer than palpa's ~500 lines on purpose: Session::Impl is one
// connection state machine (connect, limits set and read back, request queue and deadlines,
// auto-update, FAST STOP, shutdown)
// whose handlers share its members and its safety rule (a timeout or a nonsensical reply sends STOP
// and fails everything pending); split across files, that rule would have no one place to read.
#include "drivers/wsg50/session.hpp"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <set>
#include <vector>

namespace palpa::wsg50 {
namespace {

constexpr double kMm = 1e-3;

using ByteVec = std::vector<std::uint8_t>;

GripperError make_error(GripperError::Kind kind, CommandId id, std::string message,
                        StatusCode status = StatusCode::kSuccess) {
  return GripperError{kind, id, status, std::move(message)};
}

// A limit read back equals the one sent when it differs by float32 rounding at most (both cross
// the wire as float32, §1.2; a gripper that keeps them in another precision may round once more).
bool same_on_the_wire(double asked, double read) {
  return std::fabs(asked - read) <=
         4.0 * static_cast<double>(FLT_EPSILON) * std::max(1.0, std::fabs(asked));
}

std::string shortest(double v) {
  std::array<char, 32> buf{};
  std::snprintf(buf.data(), buf.size(), "%.7g", v);
  return buf.data();
}

}  // namespace

std::string_view limits_state_name(LimitsState s) {
  switch (s) {
    case LimitsState::kNotConfigured:
      return "not configured";
    case LimitsState::kPending:
      return "pending";
    case LimitsState::kVerified:
      return "verified";
    case LimitsState::kFault:
      return "fault";
  }
  return "unknown";
}

std::string_view connection_state_name(ConnectionState s) {
  switch (s) {
    case ConnectionState::kDisconnected:
      return "disconnected";
    case ConnectionState::kConnecting:
      return "connecting";
    case ConnectionState::kConnected:
      return "connected";
    case ConnectionState::kFaulted:
      return "faulted";
  }
  return "unknown";
}

std::string GripperError::describe() const {
  std::string out = command_name(command) + ": ";
  if (kind == Kind::kStatus) {
    out += status_name(status);
    if (!message.empty()) {
      out += " (" + message + ")";
    }
    return out;
  }
  return out + message;
}

std::shared_ptr<transport::ByteTransport> make_transport(asio::io_context& io,
                                                         const TransportConfig& config) {
  return std::visit(
      [&](const auto& options) -> std::shared_ptr<transport::ByteTransport> {
        using T = std::decay_t<decltype(options)>;
        if constexpr (std::is_same_v<T, transport::TcpOptions>) {
          return transport::TcpTransport::create(io, options);
        } else if constexpr (std::is_same_v<T, transport::UdpOptions>) {
          return transport::UdpTransport::create(io, options);
        } else if constexpr (std::is_same_v<T, transport::SerialOptions>) {
          return transport::SerialTransport::create(io, options);
        } else {
          return transport::CanTransport::create(io, options);
        }
      },
      config);
}

// One connection attempt's link: the transport and its write queue. A fault leaves the old link to
// finish its last writes (STOP) and close, while the session moves on to a new one.
struct Link {
  std::shared_ptr<transport::ByteTransport> transport;
  std::deque<std::shared_ptr<const ByteVec>> writes;
  bool writing = false;
  bool close_when_drained = false;
  bool shutdown_when_drained = false;
  bool closed = false;
  std::array<std::uint8_t, 4096> rx{};

  void close() {
    if (!closed) {
      closed = true;
      transport->close();
    }
  }
  void write(std::shared_ptr<const ByteVec> frame) {
    if (closed) {
      return;
    }
    writes.push_back(std::move(frame));
    if (!writing) {
      write_front();
    }
  }
  void write_front() {
    if (writes.empty()) {
      if (close_when_drained) {
        close();
      } else if (shutdown_when_drained && !closed) {
        shutdown_when_drained = false;
        transport->shutdown_send();
      }
      return;
    }
    writing = true;
    auto frame = writes.front();
    transport->async_write(*frame, [this, keep = keep_alive, frame](error_code ec, std::size_t) {
      auto self = keep.lock();
      if (!self) {
        return;
      }
      writing = false;
      if (ec) {
        writes.clear();
        return;
      }
      if (!writes.empty()) {
        writes.pop_front();
      }
      write_front();
    });
  }
  std::weak_ptr<Link> keep_alive;
};

struct Session::Impl : std::enable_shared_from_this<Impl> {
  struct Pending {
    Request request;
    CommandId id{};
    std::shared_ptr<const ByteVec> frame;
    ResponseHandler handler;
    std::unique_ptr<asio::steady_timer> timer;
    bool sent = false;
    bool got_pending = false;
  };

  Impl(asio::io_context& io_context, SessionConfig session_config,
       std::shared_ptr<transport::ByteTransport> transport)
      : io(io_context),
        config(std::move(session_config)),
        transport_override(std::move(transport)),
        parser(config.max_payload),
        connect_timer(io_context),
        backoff_timer(io_context),
        script_timer(io_context),
        linger_timer(io_context),
        backoff(config.backoff_initial) {}

  // --- state publication ----------------------------------------------------------------------
  void publish(StateChange change) {
    if (state_handler) {
      state_handler(state, change);
    }
  }
  void set_connection(ConnectionState s) {
    if (state.connection != s) {
      state.connection = s;
      publish(StateChange::kConnection);
    }
  }

  // --- connection -----------------------------------------------------------------------------
  void connect() {
    const std::uint64_t g = ++generation;
    set_connection(ConnectionState::kConnecting);
    parser.reset();
    if (link && !link->closed) {
      if (transport_override) {
        link->closed = true;  // the next link reuses its transport: the old one must not close it
      } else {
        link->close();
      }
    }
    auto t = transport_override ? transport_override : make_transport(io, config.transport);
    t->set_tap(tap);
    t->set_end_tap(end_tap);
    link = std::make_shared<Link>();
    link->transport = t;
    link->keep_alive = link;
    connect_timer.expires_after(config.connect_timeout);
    connect_timer.async_wait([self = shared_from_this(), g](error_code ec) {
      if (!ec && g == self->generation && self->state.connection == ConnectionState::kConnecting) {
        self->link->transport->close();  // the connect handler then reports the failure
      }
    });
    t->async_connect([self = shared_from_this(), g](error_code ec) {
      if (g != self->generation) {
        return;
      }
      self->connect_timer.cancel();
      if (ec) {
        self->fault(
            "connect " + self->link->transport->describe() + ": " +
                (ec == asio::error::operation_aborted ? std::string("timed out") : ec.message()),
            false);
        return;
      }
      self->on_connected(g);
    });
  }

  void on_connected(std::uint64_t g) {
    backoff = config.backoff_initial;
    ++state.connects;
    set_connection(ConnectionState::kConnected);
    read_loop(g);
    subscribe();
    apply_limits(g);
    if (config.script_poll_period_ms > 0) {
      state_script_polling = true;
      script_outstanding = false;
      script_sent = transport::Clock::now();  // the first request a period after connecting
      schedule_script_poll(g);
    }
  }

  void subscribe() {
    subscribed.clear();
    const auto enable = [&](Request r, std::uint16_t period, bool on_change) {
      if (period == 0) {
        return;
      }
      const auto id = static_cast<std::uint8_t>(request_id(r));
      std::visit(
          [&](auto& v) {
            if constexpr (requires { v.update; }) {
              v.update = AutoUpdate{true, on_change, period};
            }
          },
          r);
      subscribed.insert(id);
      send_request(
          std::move(r),
          [self = shared_from_this(), id](const GripperResult<Response>& res) {
            if (!res.ok()) {
              self->subscribed.erase(id);
            }
          },
          true);
    };
    enable(req::GetOpeningWidth{}, config.update_period_ms, false);
    enable(req::GetSpeed{}, config.update_period_ms, false);
    enable(req::GetForce{}, config.update_period_ms, false);
    enable(req::GetSystemState{}, config.state_period_ms, true);
  }

  // --- limits (session.hpp, protocols.md §1.7 0x32–0x35) ------------------------------------
  void set_limits(LimitsState s, LimitItem item = LimitItem::kNone, std::string why = {}) {
    state.limits = s;
    state.limits_fault_item = item;
    state.limits_fault = std::move(why);
    publish(StateChange::kLimits);
  }

  // Set the force limit, read it back, then the soft limits (when configured). Every step checks
  // the generation: an answer from a connection that has since faulted is not this one's.
  void apply_limits(std::uint64_t g) {
    state.force_limit.reset();
    state.soft_limits.reset();
    if (!config.force_ceiling) {
      set_limits(LimitsState::kNotConfigured);
      return;
    }
    set_limits(LimitsState::kPending);
    const double asked = static_cast<double>(static_cast<float>(*config.force_ceiling));
    const auto self = shared_from_this();
    send_request(
        req::SetForceLimit{static_cast<float>(asked)},
        [self, g, asked](const GripperResult<Response>& set) {
          if (g != self->generation) {
            return;
          }
          if (!set.ok()) {
            self->set_limits(LimitsState::kFault, LimitItem::kForceLimit,
                             "force limit: setting " + shortest(asked) +
                                 " N was refused: " + set.error().describe());
            return;
          }
          self->send_request(
              req::GetForceLimit{},
              [self, g, asked](const GripperResult<Response>& get) {
                if (g != self->generation) {
                  return;
                }
                const float* read = get.ok() ? std::get_if<float>(&get.value().data) : nullptr;
                if (read == nullptr) {
                  self->set_limits(LimitsState::kFault, LimitItem::kForceLimit,
                                   "force limit: asked " + shortest(asked) +
                                       " N, reading it back failed: " +
                                       (get.ok() ? std::string("no value in the answer")
                                                 : get.error().describe()));
                  return;
                }
                self->state.force_limit = static_cast<double>(*read);
                if (!same_on_the_wire(asked, static_cast<double>(*read))) {
                  self->set_limits(LimitsState::kFault, LimitItem::kForceLimit,
                                   "force limit: asked " + shortest(asked) +
                                       " N, the gripper reads back " +
                                       shortest(static_cast<double>(*read)) + " N");
                  return;
                }
                self->apply_soft_limits(g);
              },
              true);
        },
        true);
  }

  void apply_soft_limits(std::uint64_t g) {
    if (!config.soft_limits) {
      set_limits(LimitsState::kVerified);
      return;
    }
    const double minus = static_cast<double>(static_cast<float>(config.soft_limits->first / kMm));
    const double plus = static_cast<double>(static_cast<float>(config.soft_limits->second / kMm));
    const auto self = shared_from_this();
    const std::string asked = shortest(minus) + " mm / " + shortest(plus) + " mm";
    send_request(
        req::SetSoftLimits{static_cast<float>(minus), static_cast<float>(plus)},
        [self, g, minus, plus, asked](const GripperResult<Response>& set) {
          if (g != self->generation) {
            return;
          }
          if (!set.ok()) {
            self->set_limits(
                LimitsState::kFault, LimitItem::kSoftLimitMinus,
                "soft limits: setting " + asked + " was refused: " + set.error().describe());
            return;
          }
          self->send_request(
              req::GetSoftLimits{},
              [self, g, minus, plus, asked](const GripperResult<Response>& get) {
                if (g != self->generation) {
                  return;
                }
                const SoftLimits* read =
                    get.ok() ? std::get_if<SoftLimits>(&get.value().data) : nullptr;
                if (read == nullptr) {
                  self->set_limits(LimitsState::kFault, LimitItem::kSoftLimitMinus,
                                   "soft limits: asked " + asked + ", reading them back failed: " +
                                       (get.ok() ? std::string("no value in the answer")
                                                 : get.error().describe()));
                  return;
                }
                const auto read_minus = static_cast<double>(read->minus_mm);
                const auto read_plus = static_cast<double>(read->plus_mm);
                self->state.soft_limits = std::pair{read_minus * kMm, read_plus * kMm};
                const bool minus_ok = same_on_the_wire(minus, read_minus);
                if (!minus_ok || !same_on_the_wire(plus, read_plus)) {
                  self->set_limits(
                      LimitsState::kFault,
                      minus_ok ? LimitItem::kSoftLimitPlus : LimitItem::kSoftLimitMinus,
                      "soft limits: asked " + asked + ", the gripper reads back " +
                          shortest(read_minus) + " mm / " + shortest(read_plus) + " mm");
                  return;
                }
                self->set_limits(LimitsState::kVerified);
              },
              true);
        },
        true);
  }

  // The one place a force limit is bounded before it is sent (session.hpp).
  void clamp_force_limit(Request& r) {
    auto* set = std::get_if<req::SetForceLimit>(&r);
    if (set == nullptr || !config.force_ceiling) {
      return;
    }
    const auto ceiling = static_cast<float>(*config.force_ceiling);
    if (!(set->force <= ceiling)) {  // NaN too: a raw request is not checked otherwise
      set->force = ceiling;
      ++state.force_clamps;
    }
  }

  void read_loop(std::uint64_t g) {
    auto l = link;
    l->transport->async_read_some(
        l->rx, [self = shared_from_this(), g, l](error_code ec, std::size_t n) {
          if (g != self->generation) {
            return;
          }
          if (ec) {
            if (self->shutting_down) {
              self->finish_shutdown();
            } else {
              self->fault("read " + l->transport->describe() + ": " + ec.message(), false);
            }
            return;
          }
          self->parser.feed(std::span(l->rx).first(n));
          while (g == self->generation) {
            auto r = self->parser.next();
            if (!r) {
              break;
            }
            self->on_frame(std::move(*r));
          }
          if (g == self->generation) {
            self->read_loop(g);
          }
        });
  }

  // Fails everything pending, sends STOP first when asked and possible, and schedules a reconnect.
  void fault(const std::string& reason, bool send_stop) {
    if (shutting_down) {
      finish_shutdown();
      return;
    }
    ++generation;
    state.last_fault = reason;
    if (config.force_ceiling) {
      set_limits(LimitsState::kPending);  // the next connect sets and verifies them again
    }
    fail_all(GripperError::Kind::kTransport, "link faulted: " + reason);
    connect_timer.cancel();
    script_timer.cancel();
    if (link) {
      if (send_stop && !link->closed) {
        // Never leave the gripper moving unknowingly: STOP goes out behind any write in progress,
        // then the link closes (a real gripper enters FAST STOP on the drop as well, §1.11).
        if (link->writing && !link->writes.empty()) {
          auto front = link->writes.front();
          link->writes.clear();
          link->writes.push_back(front);
        } else {
          link->writes.clear();
        }
        link->close_when_drained = true;
        link->write(std::make_shared<const ByteVec>(encode_request(req::Stop{})));
        auto guard = std::make_shared<asio::steady_timer>(io, std::chrono::milliseconds(200));
        guard->async_wait([guard, l = link](error_code) { l->close(); });
        if (!link->writing) {
          link->close();
        }
      } else {
        link->close();
      }
    }
    set_connection(ConnectionState::kFaulted);
    if (config.reconnect) {
      backoff_timer.expires_after(backoff);
      backoff = std::min(backoff * 2, config.backoff_max);
      backoff_timer.async_wait([self = shared_from_this()](error_code ec) {
        if (!ec && !self->shutting_down) {
          self->connect();
        }
      });
    }
  }

  void fail_all(GripperError::Kind kind, const std::string& message) {
    auto all = std::move(pending);
    pending.clear();
    for (auto& [id, queue] : all) {
      for (auto& p : queue) {
        if (p->timer) {
          p->timer->cancel();
        }
        complete(*p, fail(make_error(kind, p->id, message)));
      }
    }
  }

  // Completions are posted, never called from the read or the request; posted_completions counts
  // those that have not run yet (input_waiting()).
  void complete(Pending& p, GripperResult<Response> result) {
    if (p.handler) {
      ++*posted_completions;
      asio::post(io, [h = std::move(p.handler), r = std::move(result),
                      count = posted_completions]() mutable {
        --*count;
        h(std::move(r));
      });
      p.handler = nullptr;
    }
  }

  // --- requests -------------------------------------------------------------------------------
  void send_request(Request r, ResponseHandler handler, bool internal = false) {
    const CommandId id = request_id(r);
    if (shutting_down) {
      post_error(std::move(handler),
                 make_error(GripperError::Kind::kShutdown, id, "session shutting down"));
      return;
    }
    if (state.connection != ConnectionState::kConnected) {
      post_error(std::move(handler),
                 make_error(GripperError::Kind::kNotConnected, id,
                            std::string("not connected (") +
                                std::string(connection_state_name(state.connection)) + ")"));
      return;
    }
    if (!internal && supports_auto_update(id) &&
        subscribed.contains(static_cast<std::uint8_t>(id))) {
      post_error(std::move(handler), make_error(GripperError::Kind::kInvalidArgument, id,
                                                "auto-updated by the session; read state()"));
      return;
    }
    clamp_force_limit(r);
    auto p = std::make_shared<Pending>();
    p->frame = std::make_shared<const ByteVec>(encode_request(r));
    p->request = std::move(r);
    p->id = id;
    p->handler = std::move(handler);
    auto& queue = pending[static_cast<std::uint8_t>(id)];
    queue.push_back(p);
    if (queue.size() == 1) {
      transmit(p);
    }
  }

  void post_error(ResponseHandler handler, GripperError e) {
    if (handler) {
      ++*posted_completions;
      asio::post(io,
                 [h = std::move(handler), e = std::move(e), count = posted_completions]() mutable {
                   --*count;
                   h(fail(std::move(e)));
                 });
    }
  }

  void transmit(const std::shared_ptr<Pending>& p) {
    p->sent = true;
    link->write(p->frame);
    arm_deadline(p, config.request_timeout);
  }

  void arm_deadline(const std::shared_ptr<Pending>& p, std::chrono::milliseconds timeout) {
    if (!p->timer) {
      p->timer = std::make_unique<asio::steady_timer>(io);
    }
    p->timer->expires_after(timeout);
    const std::uint64_t g = generation;
    p->timer->async_wait(
        [self = shared_from_this(), weak = std::weak_ptr<Pending>(p), g, timeout](error_code ec) {
          auto pp = weak.lock();
          if (ec || !pp || g != self->generation) {
            return;
          }
          self->on_timeout(pp, timeout);
        });
  }

  void on_timeout(const std::shared_ptr<Pending>& p, std::chrono::milliseconds timeout) {
    const std::string what = command_name(p->id) + ": no " + (p->got_pending ? "final " : "") +
                             "answer within " + std::to_string(timeout.count()) + " ms";
    if (shutting_down) {
      finish_shutdown();
      return;
    }
    pop_pending(p->id);
    complete(*p, fail(make_error(GripperError::Kind::kTimeout, p->id, what)));
    fault(what, true);
  }

  std::shared_ptr<Pending> in_flight(std::uint8_t id) {
    auto it = pending.find(id);
    if (it == pending.end() || it->second.empty() || !it->second.front()->sent) {
      return nullptr;
    }
    return it->second.front();
  }

  void pop_pending(CommandId id) {
    auto it = pending.find(static_cast<std::uint8_t>(id));
    if (it == pending.end() || it->second.empty()) {
      return;
    }
    it->second.pop_front();
    if (it->second.empty()) {
      pending.erase(it);
    } else if (state.connection == ConnectionState::kConnected) {
      transmit(it->second.front());
    }
  }

  // A reply that makes no sense for a request in flight.
  void nonsense(const std::shared_ptr<Pending>& p, const std::string& what) {
    pop_pending(p->id);
    if (p->timer) {
      p->timer->cancel();
    }
    complete(*p, fail(make_error(GripperError::Kind::kProtocol, p->id, what)));
    fault(command_name(p->id) + ": " + what, true);
  }

  void on_frame(Result<Frame, StreamError> r) {
    if (!r.ok()) {
      const StreamError& e = r.error();
      ++stream_errors;
      if (auto p = in_flight(e.id)) {
        nonsense(p, e.message());
      }
      return;  // a corrupt frame nobody waits for is counted, not acted on
    }
    const Frame& f = r.value();
    auto decoded = decode_response(f);
    auto p = in_flight(f.id);
    if (!decoded) {
      if (p) {
        nonsense(p, decoded.error().message());
      } else {
        ++unsolicited;
      }
      return;
    }
    Response& response = *decoded;
    if (subscribed.contains(f.id) && response.status == StatusCode::kSuccess) {
      publish_sample(response);
    }
    if (!p) {
      if (!subscribed.contains(f.id)) {
        ++unsolicited;
      }
      return;
    }
    if (response.status == StatusCode::kCmdPending) {
      if (!allows_pending(p->id) || p->got_pending) {
        nonsense(p, "E_CMD_PENDING where none is allowed");
        return;
      }
      p->got_pending = true;
      arm_deadline(p, config.motion_timeout);
      return;
    }
    if (p->timer) {
      p->timer->cancel();
    }
    pop_pending(p->id);
    if (response.status == StatusCode::kAccessDenied && is_motion_command(p->id) &&
        !state.fast_stop) {
      state.fast_stop = true;  // motion refused: FAST STOP (or another lock) is active
      publish(StateChange::kSystemState);
    }
    if (const auto* t = std::get_if<ScriptTactile>(&response.data); t && tactile_handler) {
      const Timestamp received = transport::Clock::now();
      if (t->tactile_port1) {
        // The two-port layout says which port each frame is from (messages.hpp).
        tactile_handler(0, std::span<const std::uint8_t, kTactileFrameSize>(t->tactile), received);
        tactile_handler(1, std::span<const std::uint8_t, kTactileFrameSize>(*t->tactile_port1),
                        received);
      } else {
        tactile_handler(config.tactile_finger,
                        std::span<const std::uint8_t, kTactileFrameSize>(t->tactile), received);
      }
    }
    if (response.status == StatusCode::kSuccess) {
      complete(*p, std::move(response));
    } else {
      complete(*p, fail(make_error(GripperError::Kind::kStatus, p->id, {}, response.status)));
    }
  }

  void publish_sample(const Response& r) {
    const Timestamp now = transport::Clock::now();
    const auto update = [&](Sample& s, double value, StateChange change) {
      s.value = value;
      s.received = now;
      ++s.sequence;
      publish(change);
    };
    if (const auto* v = std::get_if<float>(&r.data)) {
      switch (r.id) {
        case CommandId::kGetOpeningWidth:
          update(state.width, static_cast<double>(*v) * kMm, StateChange::kWidth);
          break;
        case CommandId::kGetSpeed:
          update(state.speed, static_cast<double>(*v) * kMm, StateChange::kSpeed);
          break;
        case CommandId::kGetForce:
          update(state.force, static_cast<double>(*v), StateChange::kForce);
          break;
        default:
          break;
      }
    } else if (const auto* s = std::get_if<SystemState>(&r.data)) {
      state.system = *s;
      state.system_received = now;
      state.fast_stop = s->fast_stop();
      publish(StateChange::kSystemState);
    }
  }

  // --- script polling -------------------------------------------------------------------------
  // One 0xB0 outstanding at a time (§1.8's synchronous polling), the next sent when its answer is
  // in and script_poll_period_ms has passed since it was sent: a script slower than the period
  // (§2.8: about 50 Hz) is polled back to back, at its own pace, with no wait of this side's clock
  // between an answer and the next request. (A timer of the period beside it made that wait up to
  // a period of wall time: in a lockstep world many FRI cycles, past explorer.max_finger_age.)
  // Paced by the owner (poll_script_on_cycle), this pace waits until those calls have stopped.
  void schedule_script_poll(std::uint64_t g) {
    auto due = script_sent + std::chrono::milliseconds(config.script_poll_period_ms);
    if (script_cycle_at) {
      due = std::max(due, *script_cycle_at + config.script_cycle_fallback);
    }
    if (transport::Clock::now() >= due) {
      poll_script(g);
      return;
    }
    script_timer.expires_at(due);
    script_timer.async_wait([self = shared_from_this(), g](error_code ec) {
      if (!ec) {
        self->poll_script(g);
      }
    });
  }

  void poll_script(std::uint64_t g) {
    if (g != generation || !state_script_polling || shutting_down || script_outstanding) {
      return;
    }
    script_sent = transport::Clock::now();
    script_outstanding = true;
    send_request(
        req::ScriptRead{},
        [self = shared_from_this(), g](const GripperResult<Response>& r) {
          if (g == self->generation) {
            self->script_outstanding = false;
          }
          if (!r.ok() && r.error().kind == GripperError::Kind::kStatus &&
              r.error().status == StatusCode::kCmdUnknown) {
            self->state_script_polling = false;  // §1.8: no script is running
            self->state.last_fault = "script polling stopped: " + r.error().describe();
            return;
          }
          if (g == self->generation && self->state_script_polling) {
            self->schedule_script_poll(g);
          }
        },
        true);
  }

  // --- shutdown -------------------------------------------------------------------------------
  void begin_shutdown(std::function<void()> done) {
    if (done) {
      shutdown_done.push_back(std::move(done));
    }
    if (shutting_down) {
      return;
    }
    shutting_down = true;
    backoff_timer.cancel();
    script_timer.cancel();
    connect_timer.cancel();
    fail_all(GripperError::Kind::kShutdown, "session shutting down");
    if (state.connection != ConnectionState::kConnected || !link) {
      finish_shutdown();
      return;
    }
    // §1.7 0x07: announcing before closing keeps the gripper out of FAST STOP. Then close our side
    // and wait for the gripper's (EOF), the announcement's answer, or the deadline.
    auto frame = std::make_shared<const ByteVec>(encode_request(req::Disconnect{}));
    pending[static_cast<std::uint8_t>(CommandId::kDisconnect)].push_back(std::make_shared<Pending>(
        Pending{req::Disconnect{}, CommandId::kDisconnect, frame,
                [self = shared_from_this()](const GripperResult<Response>&) {
                  self->finish_shutdown();
                },
                nullptr, true, false}));
    link->shutdown_when_drained = true;
    link->write(frame);
    linger_timer.expires_after(config.request_timeout);
    linger_timer.async_wait([self = shared_from_this()](error_code ec) {
      if (!ec) {
        self->finish_shutdown();
      }
    });
  }

  void finish_shutdown() {
    if (shutdown_finished) {
      return;
    }
    shutdown_finished = true;
    ++generation;
    linger_timer.cancel();
    pending.clear();
    if (link) {
      link->close();
    }
    set_connection(ConnectionState::kDisconnected);
    for (auto& d : shutdown_done) {
      asio::post(io, std::move(d));
    }
    shutdown_done.clear();
  }

  asio::io_context& io;
  SessionConfig config;
  std::shared_ptr<transport::ByteTransport> transport_override;
  std::shared_ptr<Link> link;
  StreamParser parser;
  asio::steady_timer connect_timer;
  asio::steady_timer backoff_timer;
  asio::steady_timer script_timer;
  asio::steady_timer linger_timer;
  std::chrono::milliseconds backoff;
  std::uint64_t generation = 0;
  std::map<std::uint8_t, std::deque<std::shared_ptr<Pending>>> pending;
  std::set<std::uint8_t> subscribed;
  GripperState state;
  StateHandler state_handler;
  TactileHandler tactile_handler;
  transport::Tap tap;
  transport::EndTap end_tap;
  bool started = false;
  bool shutting_down = false;
  bool shutdown_finished = false;
  bool state_script_polling = false;
  Timestamp script_sent;  // when the last 0xB0 of the polling went out
  std::shared_ptr<std::uint64_t> posted_completions = std::make_shared<std::uint64_t>(0);
  bool script_outstanding = false;           // a 0xB0 of the polling waits for its answer
  std::optional<Timestamp> script_cycle_at;  // the last poll_script_on_cycle()
  std::vector<std::function<void()>> shutdown_done;
  std::uint64_t stream_errors = 0;
  std::uint64_t unsolicited = 0;
};

Session::Session(asio::io_context& io, SessionConfig config,
                 std::shared_ptr<transport::ByteTransport> transport)
    : impl_(std::make_shared<Impl>(io, std::move(config), std::move(transport))) {}

// Asio's cancel()/close() throw only if the OS refuses an operation on a descriptor palpa owns;
// then ending the process is right.
// NOLINTNEXTLINE(bugprone-exception-escape)
Session::~Session() {
  // Without a running io_context there is no graceful close; drop the link and every timer.
  auto& im = *impl_;
  im.shutting_down = true;
  im.shutdown_finished = true;
  ++im.generation;
  im.backoff_timer.cancel();
  im.connect_timer.cancel();
  im.script_timer.cancel();
  im.linger_timer.cancel();
  for (auto& [id, queue] : im.pending) {
    for (auto& p : queue) {
      if (p->timer) {
        p->timer->cancel();
      }
    }
  }
  im.pending.clear();
  if (im.link) {
    im.link->close();
  }
  im.state_handler = nullptr;
  im.tactile_handler = nullptr;
}

void Session::start() {
  auto& im = *impl_;
  if (im.started) {
    return;
  }
  im.started = true;
  im.connect();
}

void Session::shutdown(std::function<void()> done) {
  impl_->begin_shutdown(std::move(done));
}

ConnectionState Session::connection_state() const {
  return impl_->state.connection;
}
bool Session::poll_script_on_cycle() {
  Impl& im = *impl_;
  // The owner paces from this call on, whether it sends or not (one on its way: it asks again).
  im.script_cycle_at = transport::Clock::now();
  if (!im.state_script_polling || im.script_outstanding || im.shutting_down ||
      im.state.connection != ConnectionState::kConnected) {
    return false;
  }
  im.script_timer.cancel();  // the own pace's wait; a wake already due finds one outstanding
  im.poll_script(im.generation);
  return true;
}

bool Session::input_waiting() noexcept {
  const Impl& im = *impl_;
  if (*im.posted_completions > 0) {
    return true;
  }
  if (im.state.connection != ConnectionState::kConnected || !im.link || im.link->closed) {
    return false;
  }
  // A frame queued behind the write in flight goes out from that write's completion.
  return im.link->writes.size() > 1 || im.link->transport->bytes_waiting() > 0;
}
const GripperState& Session::state() const {
  return impl_->state;
}
void Session::on_state(StateHandler handler) {
  impl_->state_handler = std::move(handler);
}
void Session::on_tactile(TactileHandler handler) {
  impl_->tactile_handler = std::move(handler);
}

void Session::set_tap(transport::Tap tap) {
  impl_->tap = tap;
  if (impl_->link) {
    impl_->link->transport->set_tap(std::move(tap));
  }
}

void Session::set_end_tap(transport::EndTap tap) {
  impl_->end_tap = tap;
  if (impl_->link) {
    impl_->link->transport->set_end_tap(std::move(tap));
  }
}

void Session::request(Request request, ResponseHandler handler) {
  impl_->send_request(std::move(request), std::move(handler));
}

namespace {

ResponseHandler to_response_handler(Done done) {
  return [d = std::move(done)](GripperResult<Response> r) {
    if (!d) {
      return;
    }
    if (r.ok()) {
      d(GripperResult<void>{});
    } else {
      d(fail(std::move(r).error()));
    }
  };
}

bool finite_non_negative(double v) {
  return std::isfinite(v) && v >= 0;
}

}  // namespace

void Session::homing(Done done) {
  request(req::Homing{req::HomingDirection::kDefault}, to_response_handler(std::move(done)));
}

void Session::move(double width, double speed, Done done) {
  if (!finite_non_negative(width) || !finite_non_negative(speed)) {
    impl_->post_error(to_response_handler(std::move(done)),
                      make_error(GripperError::Kind::kInvalidArgument, CommandId::kMove,
                                 "width and speed must be finite and >= 0"));
    return;
  }
  request(req::Move{false, false, static_cast<float>(width / kMm), static_cast<float>(speed / kMm)},
          to_response_handler(std::move(done)));
}

void Session::grasp(double width, double speed, std::optional<double> force_limit, Done done) {
  if (!finite_non_negative(width) || !finite_non_negative(speed) ||
      (force_limit && !finite_non_negative(*force_limit))) {
    impl_->post_error(to_response_handler(std::move(done)),
                      make_error(GripperError::Kind::kInvalidArgument, CommandId::kGrasp,
                                 "width, speed and force limit must be finite and >= 0"));
    return;
  }
  const req::Grasp g{static_cast<float>(width / kMm), static_cast<float>(speed / kMm)};
  if (!force_limit) {
    request(g, to_response_handler(std::move(done)));
    return;
  }
  std::weak_ptr<Impl> weak = impl_;
  set_force_limit(*force_limit, [weak, g, done = std::move(done)](GripperResult<void> r) mutable {
    auto im = weak.lock();
    if (!r.ok() || !im) {
      if (done) {
        done(std::move(r));
      }
      return;
    }
    im->send_request(g, to_response_handler(std::move(done)));
  });
}

void Session::release(double width, double speed, Done done) {
  if (!finite_non_negative(width) || !finite_non_negative(speed)) {
    impl_->post_error(to_response_handler(std::move(done)),
                      make_error(GripperError::Kind::kInvalidArgument, CommandId::kRelease,
                                 "width and speed must be finite and >= 0"));
    return;
  }
  request(req::Release{static_cast<float>(width / kMm), static_cast<float>(speed / kMm)},
          to_response_handler(std::move(done)));
}

void Session::stop(Done done) {
  request(req::Stop{}, to_response_handler(std::move(done)));
}

void Session::set_force_limit(double force, Done done) {
  if (!finite_non_negative(force)) {
    impl_->post_error(to_response_handler(std::move(done)),
                      make_error(GripperError::Kind::kInvalidArgument, CommandId::kSetForceLimit,
                                 "force must be finite and >= 0"));
    return;
  }
  request(req::SetForceLimit{static_cast<float>(force)}, to_response_handler(std::move(done)));
}

void Session::acknowledge_fast_stop(Done done) {
  std::weak_ptr<Impl> weak = impl_;
  request(req::AckFastStop{},
          [weak, d = to_response_handler(std::move(done))](GripperResult<Response> r) mutable {
            if (auto im = weak.lock(); im && r.ok()) {
              im->state.fast_stop = false;
              im->publish(StateChange::kSystemState);
              if (im->state.limits == LimitsState::kFault) {
                // A gripper in FAST STOP may have refused them: try once more, now it is cleared.
                im->apply_limits(im->generation);
              }
            }
            d(std::move(r));
          });
}

}  // namespace palpa::wsg50
