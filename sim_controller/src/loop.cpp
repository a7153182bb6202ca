// Cycle loop: absolute deadlines on CLOCK_MONOTONIC (or virtual time), stats, stop rules.
#include "vigil/sim/loop.hpp"

#include "vigil/core/clock.hpp"
#include "vigil/sim/ground_truth.hpp"

#include <time.h>

namespace vigil::sim {

const char* to_string(LoopEnd e) noexcept {
  switch (e) {
    case LoopEnd::Cycles:
      return "cycles";
    case LoopEnd::Duration:
      return "duration";
    case LoopEnd::Done:
      return "done";
    case LoopEnd::Signal:
      return "signal";
    case LoopEnd::VirtualTimeLimit:
      return "virtual_time_limit";
  }
  return "?";
}

namespace {

timespec to_timespec(std::int64_t ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000LL);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000LL);
  return ts;
}

/// Sleeps to the absolute deadline; false when `stop` was set meanwhile.
bool sleep_until(std::int64_t deadline, const std::atomic<bool>& stop) noexcept {
  const timespec ts = to_timespec(deadline);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (stop.load(std::memory_order_relaxed)) break;
  }
  return !stop.load(std::memory_order_relaxed);
}

/// The statistics a step's output feeds (speed, supervision ages, time to standstill).
void record_output(const firmware::StepOutput& out, bool count_program, RunStats& st,
                   bool& standstill_recorded) noexcept {
  // Before the first heartbeat (Waiting) the speed is held at 0 by design: not a slow-down.
  if (out.supervision != firmware::Supervision::Waiting &&
      out.monitor_speed_eff_pct < st.monitor_speed_min_pct) {
    st.monitor_speed_min_pct = out.monitor_speed_eff_pct;
  }
  if (out.supervision != firmware::Supervision::Off &&
      out.supervision != firmware::Supervision::Waiting) {
    st.heartbeat_age.record_ns(out.heartbeat_age_ns);
    st.echo_age.record_ns(out.echo_age_ns);
  }
  st.degradations = out.degradations;
  if (count_program && out.program_state == firmware::ProgramState::Completed) {
    st.program_completed = true;
  }
  if (!standstill_recorded && out.stop_reason == firmware::StopReason::HeartbeatLost &&
      !out.moving) {
    standstill_recorded = true;
    if (out.heartbeat_supervision == firmware::Supervision::Lost) {
      st.heartbeat_loss_to_standstill_ms = static_cast<double>(out.heartbeat_age_ns) * 1e-6;
    } else {
      st.echo_loss_to_standstill_ms = static_cast<double>(out.echo_age_ns) * 1e-6;
    }
  }
}

}  // namespace

Loop::Loop(const LoopConfig& cfg, CycleCore& core, HostLink& link, servo::ServoModel& plant,
           PendantSampler* pendant, TraceWriter* trace) noexcept
    : cfg_(cfg), core_(&core), link_(&link), plant_(&plant), pendant_(pendant), trace_(trace) {}

bool Loop::finished_work(const firmware::StepOutput& out) const noexcept {
  if (out.moving) return false;
  if (pendant_ && !pendant_->finished()) return false;
  if (cfg_.program_instructions > 0) {
    const bool completed = out.program_state == firmware::ProgramState::Completed;
    const bool stopped = out.stop_reason != firmware::StopReason::None ||
                         out.program_state == firmware::ProgramState::Aborted;
    if (!completed && !stopped) return false;
  }
  return true;
}

bool Loop::bound_reached(std::int64_t nominal, const RunStats& st, LoopEnd& end) const noexcept {
  if (cfg_.max_cycles > 0 && st.cycles >= cfg_.max_cycles) {
    end = LoopEnd::Cycles;
    return true;
  }
  if (cfg_.max_duration_ns > 0 && nominal >= cfg_.max_duration_ns) {
    end = LoopEnd::Duration;
    return true;
  }
  if (cfg_.virtual_time && nominal > cfg_.virtual_time_limit_ns) {
    end = LoopEnd::VirtualTimeLimit;
    return true;
  }
  return false;
}

void Loop::cycle(std::int64_t nominal, firmware::StepInput& in, RunStats& st) noexcept {
  firmware::StepOutput& out = st.last;
  in.time_ns = nominal;
  in.host.clear();
  link_->poll(nominal, in.host);
  for (const auto& m : in.host) {
    ++st.host_messages;
    if (m.kind == firmware::HostMessageKind::Heartbeat) {
      ++st.heartbeats_received;
      st.last_heartbeat_ns = nominal;
    }
  }
  if (pendant_) {
    pendant_->sample(nominal, in.pendant);
  } else {
    in.pendant = firmware::PendantInput{};
  }
  in.plant = plant_->feedback();

  core_->step(in, out);
  plant_->advance(out.q_cmd_rad);
  if (truth_) truth_->update(plant_->feedback().q_rad);
  if (trace_) {
    TraceRecord rec = make_trace_record(out, cfg_.dof);
    if (truth_) rec.true_clearance_mm = truth_->last_clearance_mm();
    trace_->push(rec);
  }
  in.published_state_seq = link_->publish(nominal, out);
}

bool Loop::settled(std::int64_t nominal, const firmware::StepOutput& out,
                   std::int64_t& done_since) const noexcept {
  if (!finished_work(out)) {
    done_since = -1;
    return false;
  }
  if (done_since < 0) done_since = nominal;
  return nominal - done_since >= cfg_.settle_ns;
}

LoopEnd Loop::run(const std::atomic<bool>& stop, RunStats& st) noexcept {
  firmware::StepInput in{};
  const std::int64_t period = cfg_.cycle_ns;
  std::int64_t deadline = monotonic_ns();
  std::uint64_t k = 0;  // nominal cycle index (advances over skipped deadlines too)
  std::int64_t done_since = -1;
  bool standstill_recorded = false;
  LoopEnd end = LoopEnd::Signal;
  while (true) {
    if (stop.load(std::memory_order_relaxed)) break;
    const std::int64_t nominal = static_cast<std::int64_t>(k) * period;
    if (bound_reached(nominal, st, end)) return end;
    if (!cfg_.virtual_time && !sleep_until(deadline, stop)) break;
    const std::int64_t wake = monotonic_ns();
    if (!cfg_.virtual_time) st.wake_latency.record_ns(wake - deadline);

    cycle(nominal, in, st);
    const std::int64_t work_end = monotonic_ns();
    st.compute.record_ns(work_end - wake);
    ++st.cycles;
    st.elapsed_ns = nominal;
    record_output(st.last, cfg_.program_instructions > 0, st, standstill_recorded);
    if (cfg_.stop_when_done && settled(nominal, st.last, done_since)) return LoopEnd::Done;

    ++k;
    deadline += period;
    if (!cfg_.virtual_time && work_end > deadline) {
      // Overrun: the next deadline has passed. Skip ahead to the next one in the future
      // (ros2_control habit) instead of running late cycles back to back.
      ++st.overruns;
      const std::int64_t behind = (work_end - deadline) / period + 1;
      deadline += behind * period;
      k += static_cast<std::uint64_t>(behind);
      st.skipped_cycles += static_cast<std::uint64_t>(behind);
    }
  }
  st.stopped_by_signal = true;
  return LoopEnd::Signal;
}

}  // namespace vigil::sim
