// Recording the run's trace and cutting out its completed part (trace_recording.hpp).
#include "daemon/explorer/trace_recording.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace palpa::daemon::explorer {
namespace {

using estimation::Event;
using estimation::EventKind;
using estimation::Phase;

}  // namespace

std::size_t sample_capacity(const ExplorerOptions& o) {
  if (!(o.sample_period > 0.0) || !(o.max_run_time > 0.0)) {
    return 0;  // start() refuses such options
  }
  return static_cast<std::size_t>(std::ceil(o.max_run_time / o.sample_period)) + 16;
}

void begin_trace(estimation::Trace& trace, const ExplorerOptions& o, const ExploreRequest& request,
                 const RunPlan& plan) {
  trace.header = estimation::TraceHeader{};
  trace.samples.clear();
  trace.events.clear();
  trace.header.d_offset = o.d_offset;
  trace.header.label = request.label;
  trace.header.rotation_flange_grasp = o.rotation_flange_grasp;
  if (!has_phase(plan.phases, Phase::kPadCalibration)) {
    trace.header.pad = o.pad;
  }
  trace.header.source = "palpad explorer";
  trace.samples.reserve(sample_capacity(o));  // a no-op: the constructor reserved as much
  const std::size_t per_step_events = 4;
  trace.events.reserve(64 +
                       per_step_events * static_cast<std::size_t>(std::max(0, o.pad_steps) +
                                                                  std::max(0, o.squeeze_steps)) +
                       per_step_events * (plan.poses.size() + plan.slide_ends.size()));
}

void record_event(estimation::Trace& trace, RunSink& sink, Event&& event) noexcept {
  if (trace.events.size() < trace.events.capacity()) {
    trace.events.push_back(std::move(event));
    sink.event(trace.events.back());
  } else {
    sink.event(event);
  }
}

bool record_sample(estimation::Trace& trace, RunSink& sink, const CycleInput& in, double now,
                   Phase phase, int step, const Eigen::Vector3d& velocity_grasp) noexcept {
  if (trace.samples.size() >= trace.samples.capacity()) {
    return false;
  }
  estimation::Sample& smp = trace.samples.emplace_back();
  smp.t = now;
  smp.phase = phase;
  smp.step = step;
  smp.rotation = in.rotation_base_grasp;
  smp.q = in.q;
  smp.width = in.gripper.width;
  smp.grip = in.gripper.force;
  smp.f1 = in.fingers[0].wrench;
  smp.f2 = in.fingers[1].wrench;
  if (smp.phase == Phase::kSlide) {
    smp.v = velocity_grasp;
  }
  sink.sample(smp);
  return true;
}

estimation::Trace Explorer::CompletedTraceView::build() const {
  estimation::Trace out;
  out.header = header_;
  // prefix[i]: how many kept samples come before sample i.
  std::vector<std::size_t> prefix(count_ + 1, 0);
  for (std::size_t i = 0; i < count_; ++i) {
    const bool keep = has_phase(done_, samples_[i].phase);
    prefix[i + 1] = prefix[i] + (keep ? 1 : 0);
  }
  out.samples.reserve(prefix[count_]);
  for (std::size_t i = 0; i < count_; ++i) {
    if (prefix[i + 1] != prefix[i]) {
      out.samples.push_back(samples_[i]);
    }
  }
  for (const Event& e : events_) {
    if (e.phase && has_phase(done_, *e.phase) && e.kind != EventKind::kAbort) {
      Event copy = e;
      copy.sample_index = prefix[std::min(e.sample_index, count_)];
      out.events.push_back(copy);
    }
  }
  return out;
}

}  // namespace palpa::daemon::explorer
