// In-process closed loop without DDS: firmware::Controller (virtual time, ideal servo with one
// cycle of lag) <-> PredictiveMonitor, with a fixed one-way delay, and the true clearance of
// the plant's joints as ground truth.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "vigil/firmware/controller.hpp"
#include "vigil/watchdog/predictive_monitor.hpp"
#include "vigil/watchdog/scene_oracle.hpp"
#include "vigil/wire/codec.hpp"

namespace vigil::watchdog::testing {

/// Watchdog parameters of the loop tests: the reference values (params.yaml) inline.
inline const char* kLoopParams = R"(
controller:
  cycle_ms: 16
  joint_speed_max_deg_s: [328, 300, 375, 375, 375, 600, 90]
  joint_accel_max_deg_s2: [1200, 1100, 1400, 1800, 1800, 2400, 180]
  linear_speed_max_mm_s: 1000
  linear_accel_max_mm_s2: 4000
  angular_speed_max_deg_s: 180
  angular_accel_max_deg_s2: 720
  ik_max_joint_step_deg: 11.5
  jog_tool_speed_cap_mm_s: 250
  jog_angular_speed_max_deg_s: 28.6
  jog_joint_speed_pct: 25
  jog_accel_pct: 50
  monitor_speed_slew_pct_s: 100
  estop_decel_pct: 100
watchdog:
  d_low_mm: 5
  d_high_mm: 25
  pairs:
    - {a: probe, b: table_top, d_low_mm: 20, d_high_mm: 50}
    - {a: probe, b: part, d_low_mm: 20, d_high_mm: 50}
    - {a: link2, b: link4, d_low_mm: 3, d_high_mm: 10}
)";

/// wire::RobotState from a firmware output: what the controller endpoint publishes.
inline wire::RobotState to_wire(const firmware::StepOutput& out, std::uint32_t seq) {
  wire::RobotState s = out.published();
  s.seq = seq;
  return s;
}

/// Controller configuration built from the same limits the watchdog parsed.
inline firmware::ControllerConfig controller_config(const cell::CellModel& cell,
                                                    const ControllerLimits& L, bool noise) {
  firmware::ControllerConfig c;
  c.cycle_ns = L.cycle_ns;
  c.dof = 7;
  c.arm = cell.arm;
  c.table_q_index = cell.table_q_index;
  for (std::size_t j = 0; j < 6; ++j) {
    c.q_min_rad[j] = cell.arm.q_min[j];
    c.q_max_rad[j] = cell.arm.q_max[j];
  }
  for (const auto& tj : cell.tree.joints) {
    if (tj.q_index == cell.table_q_index) {
      c.q_min_rad[6] = tj.lower;
      c.q_max_rad[6] = tj.upper;
    }
  }
  c.qd_max_rad_s = L.motion.qd_max_rad_s;
  c.qdd_max_rad_s2 = L.motion.qdd_max_rad_s2;
  c.linear_speed_max_m_s = L.motion.linear_speed_max_m_s;
  c.linear_accel_max_m_s2 = L.motion.linear_accel_max_m_s2;
  c.angular_speed_max_rad_s = L.motion.angular_speed_max_rad_s;
  c.angular_accel_max_rad_s2 = L.motion.angular_accel_max_rad_s2;
  c.ik_max_joint_step_rad = L.motion.max_joint_step_rad;
  c.jog_tool_speed_cap_m_s = L.jog.tcp_speed_m_s;
  c.jog_angular_speed_max_rad_s = L.jog.angular_speed_rad_s;
  c.jog_joint_speed_pct_max = 25.0;
  c.jog_accel_pct = 50.0;
  c.monitor_speed_slew_pct_per_s = L.monitor_slew_pct_per_s;
  c.estop_decel_pct = L.motion.stop_decel_pct;
  c.initial_q_rad = cell.home;
  c.heartbeat.enabled = false;
  c.noise.enabled = noise;
  c.noise.amplitude_rad = deg2rad(0.005);
  c.noise.seed = 3;
  return c;
}

struct LoopResult {
  std::size_t cycles = 0;
  Scalar min_true_clearance_m = 1e9;
  std::string min_pair;
  std::size_t contacts = 0;  ///< cycles with a pair below zero clearance
  std::size_t estops = 0, speed_requests = 0, warnings_samples = 0;
  std::string warn_pair;               ///< pair behind the first warning
  std::set<std::string> warned_pairs;  ///< every pair that drove a warning
  Scalar min_monitor_speed_pct = 100.0;
  bool estop_latched = false;
  std::uint32_t instructions_done = 0;
  firmware::StopReason stop_reason = firmware::StopReason::None;
  bool program_idle = false;
  // When the watchdog first acted (e-stop or monitor-speed request sent), -1: never.
  long first_estop_cycle = -1, first_speed_cycle = -1;
  std::uint64_t diagnostics = 0;         ///< samples with diagnostics (the viewers' topic)
  std::uint64_t diagnostics_wrong = 0;   ///< ... that disagree with the Actions or fail the codec
  std::uint64_t diagnostics_estops = 0;  ///< ... that say e-stop
  std::uint64_t trace_rows_checked =
      0;                               ///< trace rows (--trace) that took the published diagnostics
  std::uint64_t trace_rows_wrong = 0;  ///< ... whose path or pairs are not the published ones
  std::uint32_t first_action_state_spec_id = 0;  ///< current move id in the sample it acted on
  std::uint32_t first_action_state_done = 0;     ///< instructions_done in that sample
  std::uint32_t first_action_ctl_spec_id = 0;    ///< move the controller ran when it was sent
  long estop_latched_cycle = -1;                 ///< first cycle the controller was latched
  std::vector<std::uint32_t> move_id;            ///< per cycle: running move id (0: none)
};

/// The loop. pendant(k) gives the pendant input of cycle k. watch = false: no monitor (the
/// control run that shows the contact).
class ClosedLoop {
 public:
  ClosedLoop(const cell::CellModel& cell, geometry::Scene& truth_scene, PredictiveMonitor* monitor,
             const firmware::ControllerConfig& cfg, std::int64_t one_way_delay_ns)
      : cell_(cell),
        truth_(truth_scene),
        monitor_(monitor),
        ctl_(cfg),
        delay_ns_(one_way_delay_ns) {
    q_plant_ = cfg.initial_q_rad;
  }

  firmware::Controller& controller() { return ctl_; }

  /// Applied to every state sample before the monitor sees it (tests that hide a field).
  std::function<void(wire::RobotState&)> state_filter;
  /// Applied to the link figures before every sample (tests of the adaptive horizon): t is the
  /// loop's virtual time.
  std::function<void(link::LinkStats&, std::int64_t)> stats_filter;
  /// Sees every sample as the monitor gets it, with its Actions (bench_watchdog records them).
  std::function<void(const wire::RobotState&, const link::LinkStats&, std::int64_t, const Actions&)>
      on_sample;

  /// The diagnostics of a sample say what its Actions say, and survive the codec.
  void check_diagnostics(const wire::RobotState& st, const Actions& a, LoopResult& r) {
    wire::Diagnostics d;
    if (!monitor_->diagnostics(st, a, d)) return;
    ++r.diagnostics;
    bool ok = d.state_seq == st.seq &&
              d.path_count == std::min(monitor_->last().path_points, kMaxPathPoints) &&
              (d.decision == wire::DiagDecision::EStop) == a.estop &&
              d.beep_level == a.beep_level && d.cause == static_cast<std::uint8_t>(a.cause) &&
              (a.pair == nullptr || std::string(d.worst.name.data()) == a.pair) &&
              (a.closest_pair == nullptr || std::string(d.closest.name.data()) == a.closest_pair);
    if (d.path_count > 0) {
      const Vec3 p0 = cell_.arm.tool_pose(motion::arm_part(d.path_q_rad[0])).translation();
      ok = ok && (p0 - Vec3(d.path_tool_m[0][0], d.path_tool_m[0][1], d.path_tool_m[0][2])).norm() <
                     1e-12;
    }
    vigil_wire_Diagnostics c;
    wire::encode(d, c);
    wire::Diagnostics back;
    ok = ok && static_cast<bool>(wire::decode(c, back));
    if (!ok) ++r.diagnostics_wrong;
    if (d.decision == wire::DiagDecision::EStop) ++r.diagnostics_estops;
    // As the runtime does after publishing: the trace row of this sample keeps what viewers drew.
    monitor_->on_diagnostics(d);
    const auto rows = monitor_->trace_rows();
    if (!rows.empty() && rows.back().seq == st.seq) {
      const TraceRow& t = rows.back();
      ++r.trace_rows_checked;
      const std::size_t n = std::min<std::size_t>(t.path_count, kWatchdogTracePathPoints);
      bool same =
          t.path_count == std::min<std::size_t>(d.path_count, kWatchdogTracePathPoints) &&
          t.decision_pair == d.worst.index && t.closest_pair == d.closest.index &&
          (d.closest.index < 0 || static_cast<double>(t.closest_now_m) ==
                                      static_cast<double>(static_cast<float>(d.closest.now_m)));
      // Decimated evenly: first and last point kept, every kept point one of the path's, in order.
      const auto is = [&](std::size_t k, std::size_t i) {
        return t.path_tool_m[k][0] == static_cast<float>(d.path_tool_m[i][0]) &&
               t.path_tool_m[k][1] == static_cast<float>(d.path_tool_m[i][1]) &&
               t.path_tool_m[k][2] == static_cast<float>(d.path_tool_m[i][2]);
      };
      if (same && n > 0) same = is(0, 0) && is(n - 1, d.path_count - 1u);
      std::size_t from = 1;
      for (std::size_t k = 1; same && k + 1 < n; ++k) {
        while (from + 1 < d.path_count && !is(k, from)) ++from;
        same = from + 1 < d.path_count;
        ++from;
      }
      if (!same) ++r.trace_rows_wrong;
    }
  }

  template <typename Pendant>
  LoopResult run(std::size_t cycles, Pendant pendant, bool stop_when_idle = true) {
    LoopResult r;
    firmware::StepInput in;
    firmware::StepOutput out;
    std::uint32_t seq = 0, ms_seq = 0, es_seq = 0;
    geometry::ClearanceRequest req;
    geometry::ClearanceResult res;
    std::deque<std::pair<std::int64_t, firmware::HostMessage>> to_controller;
    std::deque<std::pair<std::int64_t, wire::RobotState>> to_pc;
    link::LinkStats stats;
    stats.rtt_last_ns = 2 * delay_ns_;
    stats.rtt_p99_ns = 2 * delay_ns_;
    stats.state_interval_ns = 32'000'000;
    for (std::size_t k = 0; k < cycles; ++k) {
      const std::int64_t t = static_cast<std::int64_t>(k) * 16'000'000;
      in = firmware::StepInput{};
      in.time_ns = t;
      in.plant.q_rad = q_plant_;
      in.pendant = pendant(k);
      while (!to_controller.empty() && to_controller.front().first <= t) {
        (void)in.host.push_back(to_controller.front().second);
        to_controller.pop_front();
      }
      ctl_.step(in, out);
      q_plant_ = out.q_cmd_rad;  // ideal servo: the measured joints follow one cycle later
      // Ground truth at the plant (noise-free) joints.
      truth_.clearance(in.plant.q_rad, req, res);
      if (res.min_distance < r.min_true_clearance_m) {
        r.min_true_clearance_m = res.min_distance;
        r.min_pair = res.closest_pair >= 0 ? truth_.pair_name(res.closest_pair) : "";
      }
      if (res.min_distance < 0.0 || res.collision) ++r.contacts;
      r.min_monitor_speed_pct = std::min(r.min_monitor_speed_pct, out.monitor_speed_eff_pct);
      r.cycles = k + 1;
      r.estop_latched = out.estop_latched;
      r.instructions_done = out.instructions_done;
      r.stop_reason = out.stop_reason;
      r.program_idle = out.program_idle;
      r.move_id.push_back(out.current.active ? out.motion.spec.id : 0u);
      if (out.estop_latched && r.estop_latched_cycle < 0)
        r.estop_latched_cycle = static_cast<long>(k);
      if (k % 2 == 0) {
        to_pc.emplace_back(t + delay_ns_, to_wire(out, ++seq));
        if (state_filter) state_filter(to_pc.back().second);
      }
      while (monitor_ && !to_pc.empty() && to_pc.front().first <= t) {
        const wire::RobotState st = to_pc.front().second;
        to_pc.pop_front();
        if (stats_filter) stats_filter(stats, t);
        const Actions a = monitor_->on_state(st, stats, t);
        if (on_sample) on_sample(st, stats, t, a);
        check_diagnostics(st, a, r);
        if (a.beep_level > 0 && monitor_->last().detail.worst_pair >= 0) {
          const std::string name = truth_.pair_name(monitor_->last().detail.worst_pair);
          if (r.warnings_samples == 0) r.warn_pair = name;
          r.warned_pairs.insert(name);
        }
        if (a.beep_level > 0) ++r.warnings_samples;
        if ((a.set_monitor_speed || (a.estop && !st.estop_latched)) && r.first_estop_cycle < 0 &&
            r.first_speed_cycle < 0) {
          r.first_action_state_spec_id = st.motion.spec.id;
          r.first_action_state_done = st.instructions_done;
          r.first_action_ctl_spec_id = out.current.active ? out.motion.spec.id : 0u;
        }
        if (a.set_monitor_speed && r.first_speed_cycle < 0)
          r.first_speed_cycle = static_cast<long>(k);
        if (a.estop && !st.estop_latched && r.first_estop_cycle < 0)
          r.first_estop_cycle = static_cast<long>(k);
        if (a.set_monitor_speed) {
          firmware::HostMessage m;
          m.kind = firmware::HostMessageKind::MonitorSpeed;
          m.seq = ++ms_seq;
          m.monitor_speed_pct = a.monitor_speed_pct;
          to_controller.emplace_back(t + delay_ns_, m);
          ++r.speed_requests;
        }
        if (a.estop && !st.estop_latched) {
          firmware::HostMessage m;
          m.kind = firmware::HostMessageKind::EStop;
          m.seq = ++es_seq;
          to_controller.emplace_back(t + delay_ns_, m);
          ++r.estops;
        }
      }
      if (stop_when_idle && k > 50 && out.program_idle && !out.moving) break;
      if (out.estop_latched && !out.moving && k > 10 && stop_when_idle) break;
    }
    return r;
  }

 private:
  const cell::CellModel& cell_;
  geometry::Scene& truth_;
  PredictiveMonitor* monitor_;
  firmware::Controller ctl_;
  std::int64_t delay_ns_;
  JointArray q_plant_{};
};

}  // namespace vigil::watchdog::testing
