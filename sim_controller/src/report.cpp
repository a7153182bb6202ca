// JSON run report (fields documented in docs/reports/controller-report.md).
#include "vigil/sim/report.hpp"

#include <fstream>

#include <cmath>
#include <iterator>

#include <nlohmann/json.hpp>

#include "percentiles_json.hpp"
#include "vigil/sim/ground_truth.hpp"

namespace vigil::sim {

namespace {

nlohmann::json percentiles_ms(const LatencyHistogram& h) {
  auto ms = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-6; };
  return {{"count", h.count()},
          {"p50", ms(h.percentile_ns(0.50))},
          {"p99", ms(h.percentile_ns(0.99))},
          {"max", ms(h.max_ns())}};
}

/// Cycles, timing, real-time set-up and allocations.
void add_timing(nlohmann::json& j, const RunStats& st, const RunInfo& info) {
  j["cycles"] = st.cycles;
  j["period_ms"] = info.period_ms;
  j["cell_dir"] = info.cell_dir;
  j["cell_fingerprint"] = info.cell_fingerprint;
  j["virtual_time"] = info.virtual_time;
  j["duration_s"] = static_cast<double>(st.elapsed_ns) * 1e-9 + info.period_ms * 1e-3;
  j["wall_s"] = info.wall_s;
  j["wake_latency_us"] = percentiles_us(st.wake_latency);
  j["compute_us"] = percentiles_us(st.compute);
  j["overruns"] = st.overruns;
  j["skipped_cycles"] = st.skipped_cycles;
  j["rt"] = {{"sched_fifo", info.rt.sched_fifo},
             {"priority", info.rt.priority},
             {"memory_locked", info.rt.memory_locked},
             {"note", info.rt.note}};
  if (info.heap_allocations_after_init >= 0) {
    j["heap_allocations_after_init"] = info.heap_allocations_after_init;
  } else {
    j["heap_allocations_after_init"] = nullptr;  // hook not linked: unknown, not zero
  }
}

/// How the run ended: mode, stop, program, inputs, native obstacles in force.
void add_outcome(nlohmann::json& j, const RunStats& st, const RunInfo& info) {
  const auto& o = st.last;
  j["final_mode"] = o.mode == firmware::Mode::Manual ? "MANUAL" : "AUTO";
  // The active reason at exit, else the most recent stop of the run (a heartbeat loss that
  // recovered still names itself); stop_active says which.
  j["stop_reason"] =
      to_string(o.stop_reason != firmware::StopReason::None ? o.stop_reason : o.last_stop_reason);
  j["stop_active"] = o.stop_reason != firmware::StopReason::None;
  j["stops"] = o.stops;
  j["program_state"] = firmware::to_string(o.program_state);
  j["fault_code"] = o.fault_code;
  j["estop_latched"] = o.estop_latched;
  j["end_reason"] = st.end_reason;
  j["program"] = info.program;
  j["pendant"] = info.pendant;
  j["params"] = info.params;
  if (!info.native_obstacles_json.empty()) {
    j["native_obstacles"] = nlohmann::json::parse(info.native_obstacles_json, nullptr, false);
  }
  j["program_instructions"] = info.program_instructions;
  j["instructions_done"] = o.instructions_done;
  j["program_completed"] = st.program_completed;
  j["monitor_speed_min"] = st.monitor_speed_min_pct;
  j["monitor_speed_final"] = o.monitor_speed_eff_pct;
}

/// Heartbeat and echo supervision: ages, degradations, losses to standstill.
void add_supervision(nlohmann::json& j, const RunStats& st, const RunInfo& info) {
  const auto& o = st.last;
  j["heartbeat_supervision"] = info.heartbeat_supervision;
  j["heartbeat_source"] = info.heartbeat_source;
  j["supervision_final"] = to_string(o.supervision);
  j["heartbeats_received"] = st.heartbeats_received;
  // Supervision on and not one heartbeat: the controller waited for a watchdog the whole run.
  j["waited_for_heartbeats"] = info.heartbeat_supervision == "on" && st.heartbeats_received == 0;
  j["host_messages"] = st.host_messages;
  j["heartbeat_age_ms"] = percentiles_ms(st.heartbeat_age);
  j["degradations"] = st.degradations;
  if (st.heartbeat_loss_to_standstill_ms >= 0.0) {
    j["heartbeat_loss_to_standstill_ms"] = st.heartbeat_loss_to_standstill_ms;
  } else {
    j["heartbeat_loss_to_standstill_ms"] = nullptr;
  }
  j["echo_age_ms"] = percentiles_ms(st.echo_age);
  j["echo_unknown"] = o.echo_unknown;
  j["heartbeat_estops"] = o.heartbeat_estops;
  j["estop_from_heartbeat"] = o.estop_from_heartbeat;
  if (st.echo_loss_to_standstill_ms >= 0.0) {
    j["echo_loss_to_standstill_ms"] = st.echo_loss_to_standstill_ms;
  } else {
    j["echo_loss_to_standstill_ms"] = nullptr;
  }
}

/// Final pose, link section, trace counts and the ground truth of the run.
void add_final_state(nlohmann::json& j, const RunStats& st, const RunInfo& info) {
  const auto& o = st.last;
  std::vector<double> q;
  for (std::size_t i = 0; i < 7 && i < o.q_meas_rad.size(); ++i)
    q.push_back(rad2deg(o.q_meas_rad[i]));
  j["final_joints_deg"] = q;
  j["final_tool_mm"] = {o.tool_p_m[0] * 1e3, o.tool_p_m[1] * 1e3, o.tool_p_m[2] * 1e3};
  if (!info.link_json.empty()) j["link"] = nlohmann::json::parse(info.link_json, nullptr, false);
  j["trace_records"] = info.trace_written;
  j["trace_dropped"] = info.trace_dropped;
  if (info.ground_truth != nullptr) {  // docs/scenarios.md, "ground truth"
    const GroundTruth& g = *info.ground_truth;
    j["contacts"] = g.contacts();
    const double min_mm = g.min_clearance_m() * 1000.0;
    if (std::isfinite(min_mm)) {
      j["min_true_clearance_mm"] = min_mm;
    } else {
      j["min_true_clearance_mm"] = nullptr;
    }
    j["min_true_clearance_pair"] = g.min_pair_name();
    j["first_contact_s"] = g.first_contact_s();
    j["ground_truth_failed_queries"] = g.failed_queries();
    j["ground_truth_pairs"] = g.pair_count();
    j["ground_truth_query_us"] = percentiles_us(g.query_cost());
  }
}

}  // namespace

std::string report_json(const RunStats& st, const RunInfo& info) {
  nlohmann::json j;
  add_timing(j, st, info);
  add_outcome(j, st, info);
  add_supervision(j, st, info);
  add_final_state(j, st, info);
  return j.dump(2) + "\n";
}

const char* to_string(ReportError e) noexcept {
  static constexpr const char* kNames[] = {"CannotOpen", "WriteFailed"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(ReportError::WriteFailed) + 1);
  const auto i = static_cast<std::size_t>(e);
  return i < std::size(kNames) ? kNames[i] : "Unknown";
}

Status<Error<ReportError>> write_report(const std::filesystem::path& file, const RunStats& stats,
                                        const RunInfo& info) {
  std::ofstream f(file);
  if (!f) {
    return Error<ReportError>{ReportError::CannotOpen,
                              file.string() + ": cannot open report file for writing"};
  }
  f << report_json(stats, info);
  f.close();
  if (!f) return Error<ReportError>{ReportError::WriteFailed, file.string() + ": write failed"};
  return {};
}

}  // namespace vigil::sim
