// The controller's cycle loop: absolute CLOCK_MONOTONIC deadlines, or virtual time.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "vigil/core/histogram.hpp"
#include "vigil/firmware/types.hpp"
#include "vigil/rt/realtime.hpp"
#include "vigil/servo/servo_model.hpp"
#include "vigil/sim/host_link.hpp"
#include "vigil/sim/pendant.hpp"
#include "vigil/sim/trace.hpp"

namespace vigil::sim {

class GroundTruth;

/// The per-cycle computation (the firmware core in the executable; a mock in tests).
class CycleCore {
 public:
  virtual ~CycleCore() = default;
  virtual void step(const firmware::StepInput& in, firmware::StepOutput& out) noexcept = 0;
};

struct LoopConfig {
  std::int64_t cycle_ns = 16'000'000;
  std::size_t dof = 7;
  bool virtual_time = false;
  std::uint64_t max_cycles = 0;      ///< 0: no bound
  std::int64_t max_duration_ns = 0;  ///< 0: no bound (nominal time)
  /// Stop once the program has finished (or stopped on a fault), the pendant script has run
  /// out and the robot stands still, plus settle_ns. Used in virtual time without a bound.
  bool stop_when_done = false;
  std::int64_t settle_ns = 500'000'000;
  std::size_t program_instructions = 0;
  /// Never an endless loop in virtual time: hard bound on nominal time.
  std::int64_t virtual_time_limit_ns = 3600LL * 1'000'000'000LL;
};

/// Real-time set-up: shared with vigil-watchdog (common/rt).
using rt::RtSetup;
using rt::setup_realtime;

/// Everything the report needs from a run (fixed memory: safe to fill from the loop).
struct RunStats {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;        ///< cycles whose work ended past the next deadline
  std::uint64_t skipped_cycles = 0;  ///< deadlines skipped after overruns (ros2_control style)
  LatencyHistogram wake_latency;     ///< actual wake-up minus scheduled deadline (real time)
  LatencyHistogram compute;          ///< cycle start to end of publish
  LatencyHistogram heartbeat_age;    ///< out.heartbeat_age_ns while supervision is on
  LatencyHistogram echo_age;         ///< out.echo_age_ns once the PC has echoed a state
  double monitor_speed_min_pct = 100.0;
  std::uint64_t heartbeats_received = 0;
  std::uint64_t host_messages = 0;
  std::uint32_t degradations = 0;
  std::int64_t last_heartbeat_ns = -1;  ///< nominal time of the last heartbeat delivered
  /// Heartbeat loss to standstill (ms): last heartbeat delivery to the first standstill cycle
  /// after a HeartbeatLost stop; -1 when no such stop happened.
  double heartbeat_loss_to_standstill_ms = -1.0;
  /// The same for a stop the echo age caused while heartbeats were on time (a blind or
  /// lagging watchdog): the echo age at the first standstill cycle; -1 when none.
  double echo_loss_to_standstill_ms = -1.0;
  bool program_completed = false;
  bool stopped_by_signal = false;
  std::string end_reason;  ///< why the loop ended (set after the loop)
  firmware::StepOutput last{};
  std::int64_t elapsed_ns = 0;  ///< nominal time of the last cycle
};

enum class LoopEnd : std::uint8_t { Cycles, Duration, Done, Signal, VirtualTimeLimit };
const char* to_string(LoopEnd e) noexcept;

class Loop {
 public:
  /// pendant and trace may be null. Everything is referenced, not owned.
  Loop(const LoopConfig& cfg, CycleCore& core, HostLink& link, servo::ServoModel& plant,
       PendantSampler* pendant, TraceWriter* trace) noexcept;
  /// Runs until a bound, `done` or `stop` (set by a signal handler). Fills `stats`.
  /// After the first cycle's set-up nothing here allocates.
  LoopEnd run(const std::atomic<bool>& stop, RunStats& stats) noexcept;
  /// Optional ground truth (not owned): updated every cycle from the plant's true joints,
  /// outside the firmware; its clearance goes into the trace.
  void set_ground_truth(GroundTruth* truth) noexcept { truth_ = truth; }

 private:
  bool finished_work(const firmware::StepOutput& out) const noexcept;
  /// True (with `end`) when a bound ends the run before the cycle at `nominal`.
  bool bound_reached(std::int64_t nominal, const RunStats& st, LoopEnd& end) const noexcept;
  /// One cycle at `nominal`: link, pendant and plant in; step; plant, truth, trace, link out.
  void cycle(std::int64_t nominal, firmware::StepInput& in, RunStats& st) noexcept;
  /// stop_when_done: true once the work has stayed done for settle_ns (done_since: -1 = not).
  bool settled(std::int64_t nominal, const firmware::StepOutput& out,
               std::int64_t& done_since) const noexcept;
  LoopConfig cfg_;
  CycleCore* core_;
  HostLink* link_;
  servo::ServoModel* plant_;
  PendantSampler* pendant_;
  TraceWriter* trace_;
  GroundTruth* truth_ = nullptr;
};

}  // namespace vigil::sim
