// PredictiveMonitor: prediction -> swept check -> decision, per state sample.
#include "vigil/watchdog/predictive_monitor.hpp"
#include "vigil/cell/scene_from_cell.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "vigil/geometry/start_pose.hpp"
#include "vigil/watchdog/scene_oracle.hpp"

namespace vigil::watchdog {
namespace {

Scalar finite_or(Scalar v, Scalar fallback) noexcept { return std::isfinite(v) ? v : fallback; }

/// The pre-motion check is not on the per-sample path: it may bisect to the deepest level with
/// a budget large enough that a clear move is proven clear rather than refused as unproven.
SweptConfig premotion_config(SweptConfig c) noexcept {
  c.max_depth = kMaxSweepDepth;
  c.max_queries = std::max<std::size_t>(c.max_queries, kPremotionSweepQueries);
  c.stop_after_violation = false;  // the refusal names the smallest clearance of the whole move
  return c;
}

/// Per sample the decision acts on the first violation: the sweep need not go beyond it.
SweptConfig per_sample_config(SweptConfig c) noexcept {
  c.stop_after_violation = true;
  return c;
}

}  // namespace

PredictiveMonitor::PredictiveMonitor(const cell::CellModel& cell, const WatchdogParams& params,
                                     ClearanceOracle& oracle)
    : cell_(cell),
      params_(params),
      oracle_(oracle),
      checker_(oracle, per_sample_config(params.swept)),
      premotion_checker_(oracle, premotion_config(params.swept)),
      jog_(params.jog),
      auto_(cell.arm, params.controller),
      decider_(params.decision),
      link_health_(
          LinkHealthConfig{params.horizon.burst_window_ns, params.horizon.burst_decay_ns}) {}

void PredictiveMonitor::predict_manual(const wire::RobotState& st, const Horizon& h0) noexcept {
  JogSample s;
  s.time_ns = st.controller_time_ns;
  s.q_rad = st.q_meas_rad;
  s.tool_p_m = Vec3(st.tool_p_m[0], st.tool_p_m[1], st.tool_p_m[2]);
  s.tool_R =
      Quat(st.tool_quat_wxyz[0], st.tool_quat_wxyz[1], st.tool_quat_wxyz[2], st.tool_quat_wxyz[3])
          .normalized();
  jog_.push(s);
  const JogEstimate e = jog_.identify(cell_.arm.jacobian(motion::arm_part(st.q_meas_rad)));
  trace_.jog_model = e.model;
  path_.points.clear();
  MotionContext& c = path_.ctx;
  c = MotionContext{};
  c.reaction_s = h0.reaction_s;
  c.margin = params_.stop_margin_m;
  if (e.model != JogModel::Joint && e.model != JogModel::Cartesian) {
    append_point(path_, PathPoint{st.q_meas_rad, 0.0});
    trace_.horizon = h0;
    return;
  }
  const ControllerLimits& L = params_.controller;
  const Scalar v = e.speed_m_s;
  const Scalar v_cap = jog_speed_cap(e, L.jog);
  // Braking in sigma units: the slowest of the moving axes decides (e-stop at the limits).
  Scalar a_b = std::numeric_limits<Scalar>::infinity();
  if (e.model == JogModel::Joint) {
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      const Scalar rate = std::abs(e.dq_dsigma[j]);
      if (rate > 1e-6 && L.joint_stop_decel_rad_s2[j] > 0.0)
        a_b = std::min(a_b, L.joint_stop_decel_rad_s2[j] / rate);
    }
  } else {
    const Scalar lin = e.dp_dsigma.norm();
    if (lin > 1e-6) a_b = std::min(a_b, L.linear_stop_decel_m_s2 / lin);
    if (std::abs(e.dtheta_dsigma) > 1e-6)
      a_b = std::min(a_b, L.angular_stop_decel_rad_s2 / std::abs(e.dtheta_dsigma));
  }
  if (!std::isfinite(a_b) || a_b <= 0.0) a_b = 1.0;
  a_b *= std::clamp(params_.brake_factor, 0.05, 1.0);
  const Scalar t_r = h0.reaction_s;
  const Scalar v_r = std::min(v_cap, std::max(v, v + std::max(e.accel_m_s2, 0.0) * t_r));
  const Horizon h = [&] {
    Horizon x = h0;
    const Scalar brake_s = v_r / a_b;
    x.stop_s = x.reaction_s + brake_s;
    x.warn_s = x.stop_s + params_.horizon.warn_lookahead_s;
    return x;
  }();
  trace_.horizon = h;
  c.speed = v;
  c.estop_decel = a_b;
  c.stop_distance = jog_travel(v, e.accel_m_s2, v_cap, t_r) + v_r * v_r / (2.0 * a_b);
  // Warning path: keep jogging as identified (no braking) for the whole warning horizon.
  const Scalar sigma_end =
      std::max(c.stop_distance, jog_travel(v, std::max(e.accel_m_s2, 0.0), v_cap, h.warn_s));
  const Scalar step = std::max(v_r, 1e-3) * params_.path_step_s;
  const auto n = static_cast<std::size_t>(std::clamp(std::ceil(sigma_end / std::max(step, 1e-6)),
                                                     1.0, static_cast<Scalar>(kMaxPathPoints - 1)));
  ArmJoints seed = motion::arm_part(e.model == JogModel::Joint ? e.q_now_rad : st.q_meas_rad);
  for (std::size_t i = 0; i <= n; ++i) {
    const Scalar sigma = sigma_end * static_cast<Scalar>(i) / static_cast<Scalar>(n);
    PathPoint p;
    p.sigma = sigma;
    if (e.model == JogModel::Joint) {
      p.q_rad = jog_joints_at(e, sigma);
    } else {
      ArmJoints qa{};
      if (!cell_.arm.solve_nearest(jog_tool_at(e, sigma), seed, qa)) break;  // the jog stops there
      p.q_rad = st.q_meas_rad;
      for (std::size_t j = 0; j < kArmJoints; ++j) p.q_rad[j] = qa[j];
      if (cell_.table_q_index >= 0)
        p.q_rad[static_cast<std::size_t>(cell_.table_q_index)] = e.table_rad;
      seed = qa;
    }
    append_point(path_, p);
  }
  if (path_.points.empty()) append_point(path_, PathPoint{st.q_meas_rad, 0.0});
}

Scalar PredictiveMonitor::margin_units(const motion::MoveState& move) const noexcept {
  // The stop margin is in metres; convert to path units with the fastest body's travel per
  // unit s: the swept check's own motion bound over the whole move.
  Scalar body_per_s = 0.0;
  const std::size_t pairs = std::min(oracle_.pair_count(), kMaxPairs);  // what the checker covers
  for (std::size_t p = 0; p < pairs; ++p)
    body_per_s = std::max(body_per_s, checker_.motion_bound(p, move.q_start_rad, move.q_dest_rad));
  return body_per_s > 1e-9 && std::isfinite(body_per_s) ? params_.stop_margin_m / body_per_s : 0.0;
}

void PredictiveMonitor::predict_auto(const wire::RobotState& st,
                                     const LinkTiming& timing) noexcept {
  motion::MoveState move;
  motion::SpeedState speed = auto_.speed_state(st);
  path_.points.clear();
  path_.ctx = MotionContext{};
  path_.has_next = false;
  const bool current = auto_.reconstruct(st, move, speed);
  if (!current) move = motion::MoveState{};
  // The next move: only when the controller will go on by itself (AUTO, no stop latched).
  NextMove next;
  const bool runs_on = st.mode == wire::Mode::Auto && !st.estop_latched;
  const bool have_next =
      runs_on && auto_.reconstruct_next(st, current ? st.motion.q_dest_rad : st.q_cmd_rad, next);
  if (!current && !have_next) {
    trace_.horizon = compute_horizon(params_.horizon, timing, 0.0);
    path_.ctx.reaction_s = trace_.horizon.reaction_s;
    append_point(path_, PathPoint{st.q_cmd_rad, 0.0});
    return;
  }
  const Scalar bf = std::clamp(params_.brake_factor, 0.05, 1.0);
  const Scalar stop_s = current ? motion::stopping(move, auto_.dt()).time_s / bf : 0.0;
  const Horizon h = compute_horizon(params_.horizon, timing, stop_s);
  trace_.horizon = h;
  PredictRequest req;
  req.move = &move;
  req.speed = &speed;
  req.q_now = st.q_cmd_rad;
  req.reaction_s = h.reaction_s;
  req.lookahead_s = params_.horizon.warn_lookahead_s;
  req.brake_factor = params_.brake_factor;
  req.slow_factor = params_.slow_decel_factor;
  req.step_s = params_.path_step_s;
  req.next = have_next ? &next : nullptr;
  auto_.predict(req, path_);
  path_.ctx.margin = current ? margin_units(move) : 0.0;
  if (path_.has_next) path_.next_ctx.margin = margin_units(next.move);
}

LinkTiming PredictiveMonitor::observe_link(const wire::RobotState& st, const link::LinkStats& stats,
                                           std::int64_t now_ns) noexcept {
  if (!have_mode_ || st.mode != last_mode_ || st.controller_time_ns <= last_controller_ns_)
    jog_.reset();
  have_mode_ = true;
  last_mode_ = st.mode;
  last_controller_ns_ = st.controller_time_ns;
  // The link as it is lately (bursts, RTT tail): the horizon widens with it (docs/watchdog.md).
  link_health_.on_sample(LinkSample{stats.states_lost, st.seq, st.echo_heartbeat_seq,
                                    stats.ack_miss_run, stats.rtt_count, stats.rtt_last_ns},
                         now_ns);
  trace_.link = link_health_.estimate(now_ns);
  LinkTiming timing;
  timing.rtt_last_ns = stats.rtt_last_ns;
  timing.rtt_tail_ns = std::max<std::int64_t>(trace_.link.rtt_tail_ns, 0);
  timing.state_interval_ns = stats.state_interval_ns;
  timing.state_age_ns = stats.state_age_ns;
  timing.burst_packets = trace_.link.burst;
  return timing;
}

MotionContext PredictiveMonitor::decision_context(const wire::RobotState& st, bool manual,
                                                  std::int64_t now_ns,
                                                  bool& in_next) const noexcept {
  // The units of the move in which the first violation lies (the next move: its own).
  in_next = !manual && path_.has_next && swept_.ok && swept_.first_violation_pair >= 0 &&
            swept_.first_violation_sigma >= path_.next_sigma0;
  MotionContext ctx = in_next ? path_.next_ctx : path_.ctx;
  ctx.mode = trace_.mode;
  ctx.now_ns = now_ns;
  ctx.estop_latched = st.estop_latched;
  if (manual) {
    ctx.monitor_pct = st.monitor_speed_eff_pct;
    ctx.monitor_cmd_pct = st.monitor_speed_cmd_pct;
  }
  return ctx;
}

Actions PredictiveMonitor::to_actions(const wire::RobotState& st, const Decision& d,
                                      bool manual) noexcept {
  Actions a;
  a.beep_level = d.beep_level;
  a.message_code = d.message_code;
  a.estop = d.estop;
  a.set_monitor_speed = !manual && d.set_monitor_speed;  // MANUAL: the controller rejects it
  a.monitor_speed_pct = std::clamp(finite_or(d.monitor_speed_pct, 0.0), 0.0, 100.0);
  a.slowing = !manual && d.slowing;
  a.cause = trace_.detail.cause;
  a.horizon_s = trace_.horizon.stop_s;
  a.time_s =
      static_cast<Scalar>(st.cycle) * static_cast<Scalar>(params_.controller.cycle_ns) * 1e-9;
  a.queries = static_cast<std::uint16_t>(std::min<std::size_t>(swept_.queries, 65535));
  if (swept_.budget_exhausted) ++unproven_samples_;
  describe(a);
  if (trace_.horizon.retry_periods > params_.horizon.retry_periods) ++widened_samples_;
  max_retry_used_ = std::max(max_retry_used_, trace_.horizon.retry_periods);
  rtt_tail_max_ns_ = std::max(rtt_tail_max_ns_, trace_.link.rtt_tail_ns);
  return a;
}

void PredictiveMonitor::apply_horizon_cap(const wire::RobotState& st, bool manual,
                                          Actions& a) noexcept {
  if (trace_.horizon.capped) {
    // The link loses more in a row than the capped horizon allows for: fail safe. AUTO halts by
    // monitor speed (the program resumes once the burst has decayed below the cap); a MANUAL jog
    // that moves is stopped (docs/watchdog.md, "Horizon").
    ++capped_samples_;
    const bool jogging =
        trace_.jog_model == JogModel::Joint || trace_.jog_model == JogModel::Cartesian;
    if (!manual && !st.estop_latched) {
      a.set_monitor_speed = true;
      a.monitor_speed_pct = 0.0;
      a.slowing = true;
      if (a.cause == Cause::None) a.cause = Cause::LinkFault;
      link_halt_ = true;
    } else if (manual && jogging && !a.estop) {
      a.estop = true;
      a.cause = Cause::LinkFault;
    }
  } else if (link_halt_) {
    // The burst has decayed below the cap: release the halt (the decider's own target, else
    // full speed) until the controller has taken it.
    if (manual || st.estop_latched) {
      link_halt_ = false;
    } else {
      if (!a.set_monitor_speed) {
        a.set_monitor_speed = true;
        a.monitor_speed_pct = 100.0;
      }
      if (st.monitor_speed_cmd_pct >= a.monitor_speed_pct - 1e-6) link_halt_ = false;
    }
  }
}

Actions PredictiveMonitor::on_state(const wire::RobotState& st, const link::LinkStats& stats,
                                    std::int64_t now_ns) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  ++samples_;
  const LinkTiming timing = observe_link(st, stats, now_ns);
  const bool manual = st.mode == wire::Mode::Manual;
  trace_.mode = manual ? OperatingMode::Manual : OperatingMode::Auto;
  if (manual) {
    predict_manual(st, compute_horizon(params_.horizon, timing, 0.0));
  } else {
    trace_.jog_model = JogModel::Unknown;
    predict_auto(st, timing);
  }
  checker_.check(std::span<const PathPoint>(path_.points.data(), path_.points.size()), swept_);
  bool in_next = false;
  const MotionContext ctx = decision_context(st, manual, now_ns, in_next);
  const Decision d = decider_.decide(swept_, oracle_, ctx, &trace_.detail);
  trace_.decision = d;
  trace_.path_points = path_.points.size();
  trace_.queries = swept_.queries;
  trace_.stop_distance = ctx.stop_distance;
  if (swept_.ok) {
    for (std::size_t p = 0; p < swept_.pair_count; ++p)
      min_predicted_m_ = std::min(min_predicted_m_, swept_.pairs[p].min_sample_m);
  }
  Actions a = to_actions(st, d, manual);
  apply_horizon_cap(st, manual, a);
  const auto t1 = std::chrono::steady_clock::now();
  const std::int64_t query_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
  query_ns_.record_ns(query_ns);
  if (!trace_file_.empty()) record_trace(st, ctx, in_next, query_ns);
  return a;
}

void PredictiveMonitor::describe(Actions& a) const noexcept {
  if (!swept_.ok) return;
  // The pair behind the decision: the cause's, else the one driving the beep.
  const int p = trace_.detail.cause_pair >= 0 ? trace_.detail.cause_pair : trace_.detail.worst_pair;
  if (p >= 0 && static_cast<std::size_t>(p) < swept_.pair_count) {
    const auto pi = static_cast<std::size_t>(p);
    const PairSweep& ps = swept_.pairs[pi];
    a.pair = oracle_.pair_name(pi);
    a.pair_now_m = ps.now_m;
    a.pair_predicted_m = std::min(ps.min_sample_m, ps.min_bound_m);
    a.pair_d_low_m = oracle_.d_low(pi);
  }
  // The pair nearest its d_low now (the status line's).
  Scalar best = kNoViolation;
  for (std::size_t q = 0; q < swept_.pair_count; ++q) {
    const Scalar above = swept_.pairs[q].now_m - oracle_.d_low(q);
    if (above < best) {
      best = above;
      a.closest_pair = oracle_.pair_name(q);
      a.closest_m = swept_.pairs[q].now_m;
      a.closest_d_low_m = oracle_.d_low(q);
    }
  }
}

static_assert(static_cast<std::uint8_t>(Cause::FrozenController) == wire::kDiagCauseMax);

bool PredictiveMonitor::diagnostics(const wire::RobotState& st, const Actions& a,
                                    wire::Diagnostics& d) const noexcept {
  d.state_seq = st.seq;
  d.cycle = st.cycle;
  d.mode = st.mode;
  d.dof = st.dof;
  const std::size_t n = std::min(path_.points.size(), kMaxPathPoints);
  d.path_count = static_cast<std::uint16_t>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const JointArray& q = path_.points[i].q_rad;
    const Vec3 p = cell_.arm.tool_pose(motion::arm_part(q)).translation();
    d.path_tool_m[i] = {p.x(), p.y(), p.z()};
    d.path_q_rad[i] = q;
  }
  d.horizon_s = trace_.horizon.stop_s;
  d.reaction_s = trace_.horizon.reaction_s;
  d.queries = a.queries;
  const auto fill = [&](int index, wire::DiagPair& out) noexcept {
    out = wire::DiagPair{};
    if (!swept_.ok || index < 0 || static_cast<std::size_t>(index) >= swept_.pair_count) return;
    const auto pi = static_cast<std::size_t>(index);
    out.index = static_cast<std::int16_t>(index);
    std::snprintf(out.name.data(), out.name.size(), "%s", oracle_.pair_name(pi));
    out.now_m = swept_.pairs[pi].now_m;
    out.predicted_m = std::min(swept_.pairs[pi].min_sample_m, swept_.pairs[pi].min_bound_m);
    out.d_low_m = oracle_.d_low(pi);
    out.d_high_m = oracle_.d_high(pi);
  };
  fill(trace_.detail.cause_pair >= 0 ? trace_.detail.cause_pair : trace_.detail.worst_pair,
       d.worst);
  // The pair nearest its d_low now, as describe() picks it for the status line.
  int closest = -1;
  Scalar best = kNoViolation;
  for (std::size_t q = 0; swept_.ok && q < swept_.pair_count; ++q) {
    const Scalar above = swept_.pairs[q].now_m - oracle_.d_low(q);
    if (above < best) {
      best = above;
      closest = static_cast<int>(q);
    }
  }
  fill(closest, d.closest);
  d.decision = a.estop            ? wire::DiagDecision::EStop
               : a.slowing        ? wire::DiagDecision::Slow
               : a.beep_level > 0 ? wire::DiagDecision::Beep
                                  : wire::DiagDecision::None;
  d.beep_level = a.beep_level;
  d.set_speed = a.set_monitor_speed;
  d.speed_target_pct = a.monitor_speed_pct;
  d.cause = static_cast<std::uint8_t>(a.cause);
  d.query_ok = swept_.ok;
  return true;
}

void PredictiveMonitor::on_diagnostics(const wire::Diagnostics& d) noexcept {
  // Only the row of this very sample (a dropped row leaves the last kept one alone).
  if (trace_rows_.empty() || trace_rows_.back().seq != d.state_seq ||
      trace_rows_.back().cycle != d.cycle)
    return;
  TraceRow& r = trace_rows_.back();
  r.decision_pair = d.worst.index;
  r.decision_now_m = static_cast<float>(d.worst.now_m);
  r.decision_predicted_m = static_cast<float>(d.worst.predicted_m);
  r.closest_pair = d.closest.index;
  r.closest_now_m = static_cast<float>(d.closest.now_m);
  r.closest_predicted_m = static_cast<float>(d.closest.predicted_m);
  // Decimated evenly, first and last point kept.
  const std::size_t n = std::min<std::size_t>(d.path_count, kMaxPathPoints);
  const std::size_t keep = std::min(n, kWatchdogTracePathPoints);
  for (std::size_t k = 0; k < keep; ++k) {
    const std::size_t i = keep > 1 ? (k * (n - 1) + (keep - 1) / 2) / (keep - 1) : 0;
    for (std::size_t c = 0; c < 3; ++c)
      r.path_tool_m[k][c] = static_cast<float>(d.path_tool_m[i][c]);
  }
  r.path_count = static_cast<std::uint8_t>(keep);
}

void PredictiveMonitor::at_exit() {
  if (trace_file_.empty()) return;
  const Status<Error<TraceError>> st = write_trace();
  trace_written_ = st.ok();
  trace_error_ = st.ok() ? std::string() : st.error().message;
  if (!trace_written_) std::fprintf(stderr, "vigil-watchdog: %s\n", trace_error_.c_str());
}

void PredictiveMonitor::enable_trace(const std::filesystem::path& file) {
  trace_file_ = file;
  trace_rows_.clear();
  trace_rows_.reserve(kMaxWatchdogTraceRows);
}

void PredictiveMonitor::record_trace(const wire::RobotState& st, const MotionContext& ctx,
                                     bool in_next, std::int64_t query_ns) noexcept {
  if (trace_rows_.size() >= trace_rows_.capacity()) {
    ++trace_dropped_;  // the reserve is the bound: never reallocate on the per-sample path
    return;
  }
  TraceRow r;
  r.cycle = st.cycle;
  r.seq = st.seq;
  r.mode = trace_.mode;
  r.jog_model = trace_.jog_model;
  r.next_move = in_next;
  r.reaction_s = trace_.horizon.reaction_s;
  r.stop_s = trace_.horizon.stop_s;
  r.path_points = static_cast<std::uint16_t>(std::min<std::size_t>(trace_.path_points, 65535));
  r.queries = static_cast<std::uint16_t>(std::min<std::size_t>(trace_.queries, 65535));
  if (swept_.ok) {
    for (std::size_t p = 0; p < swept_.pair_count; ++p) {
      r.now_clearance_m = std::min(r.now_clearance_m, swept_.pairs[p].now_m);
      r.min_predicted_m = std::min(r.min_predicted_m, swept_.pairs[p].min_sample_m);
    }
  }
  r.closing_predicted_m = trace_.detail.predicted_clearance_m;
  r.worst_pair = trace_.detail.worst_pair;
  r.cause = trace_.detail.cause;
  r.cause_pair = trace_.detail.cause_pair;
  r.budget_exhausted = swept_.budget_exhausted;
  r.distance_to_violation = trace_.detail.distance_to_violation;
  r.stop_distance = ctx.stop_distance;
  r.beep_level = trace_.decision.beep_level;
  r.estop = trace_.decision.estop;
  r.set_speed = trace_.decision.set_monitor_speed;
  r.speed_pct = trace_.decision.monitor_speed_pct;
  r.query_ns = query_ns;
  r.link = trace_.link;
  r.retry_periods = trace_.horizon.retry_periods;
  r.horizon_capped = trace_.horizon.capped;
  trace_rows_.push_back(r);
}

const char* to_string(TraceError e) noexcept {
  switch (e) {
    case TraceError::CannotOpen:
      return "cannot_open";
    case TraceError::WriteFailed:
      return "write_failed";
  }
  return "invalid";
}

Status<Error<TraceError>> PredictiveMonitor::write_trace() const {
  std::FILE* f = std::fopen(trace_file_.c_str(), "w");
  if (f == nullptr) {
    return Error<TraceError>{TraceError::CannotOpen,
                             trace_file_.string() + ": cannot write the trace"};
  }
  auto mm = [](Scalar m) { return std::isfinite(m) && m < kNoViolation ? 1e3 * m : std::nan(""); };
  auto num = [](Scalar v) { return std::isfinite(v) && v < kNoViolation ? v : std::nan(""); };
  const Scalar cycle_s = static_cast<Scalar>(params_.controller.cycle_ns) * 1e-9;
  std::fprintf(
      f,
      "time_s,cycle,seq,mode,jog_model,violation_in_next_move,reaction_s,stop_horizon_s,path_"
      "points,queries,"
      "now_clearance_mm,predicted_clearance_mm,closing_clearance_mm,worst_pair,cause,cause_pair,"
      "budget_exhausted,"
      "distance_to_violation,stop_distance,beep_level,estop,speed_request,speed_pct,query_us,"
      "rx_burst,tx_burst,ack_burst,burst,retry_periods,horizon_capped,rtt_tail_ms,"
      "path_tool_mm,pair_now_mm,pair_predicted_mm,pair_d_low_mm,pair_d_high_mm,closest_pair,"
      "closest_now_mm,"
      "closest_predicted_mm,closest_d_low_mm,closest_d_high_mm\n");
  const auto pair_ok = [&](int p) {
    return p >= 0 && static_cast<std::size_t>(p) < oracle_.pair_count();
  };
  const auto band = [&](int p, bool high) {
    return pair_ok(p) ? mm(high ? oracle_.d_high(static_cast<std::size_t>(p))
                                : oracle_.d_low(static_cast<std::size_t>(p)))
                      : std::nan("");
  };
  for (const TraceRow& r : trace_rows_) {
    const char* pair =
        r.worst_pair >= 0 ? oracle_.pair_name(static_cast<std::size_t>(r.worst_pair)) : "";
    const char* cpair =
        r.cause_pair >= 0 ? oracle_.pair_name(static_cast<std::size_t>(r.cause_pair)) : "";
    const double rtt_tail_ms =
        r.link.rtt_tail_ns >= 0 ? static_cast<double>(r.link.rtt_tail_ns) / 1e6 : std::nan("");
    std::fprintf(f,
                 "%.3f,%llu,%u,%s,%s,%d,%.4f,%.4f,%u,%u,%.2f,%.2f,%.2f,%s,%s,%s,%d,%.5g,%.5g,%u,%d,"
                 "%d,%.1f,%.1f,"
                 "%d,%d,%d,%d,%d,%d,%.3f",
                 static_cast<double>(r.cycle) * cycle_s, static_cast<unsigned long long>(r.cycle),
                 r.seq, r.mode == OperatingMode::Auto ? "AUTO" : "MANUAL", to_string(r.jog_model),
                 r.next_move ? 1 : 0, r.reaction_s, r.stop_s, r.path_points, r.queries,
                 mm(r.now_clearance_m), mm(r.min_predicted_m), mm(r.closing_predicted_m), pair,
                 r.cause == Cause::None ? "" : to_string(r.cause), cpair,
                 r.budget_exhausted ? 1 : 0, num(r.distance_to_violation), num(r.stop_distance),
                 r.beep_level, r.estop ? 1 : 0, r.set_speed ? 1 : 0, r.speed_pct,
                 static_cast<double>(r.query_ns) / 1000.0, r.link.rx_burst, r.link.tx_burst,
                 r.link.ack_burst, r.link.burst, r.retry_periods, r.horizon_capped ? 1 : 0,
                 rtt_tail_ms);
    // What the viewer drew: the path (never the last cell: it may be empty), the decision pair
    // and the closest pair with their bands.
    std::fputc(',', f);
    for (std::size_t k = 0; k < r.path_count; ++k) {
      std::fprintf(f, "%s%.1f %.1f %.1f", k ? ";" : "",
                   1e3 * static_cast<double>(r.path_tool_m[k][0]),
                   1e3 * static_cast<double>(r.path_tool_m[k][1]),
                   1e3 * static_cast<double>(r.path_tool_m[k][2]));
    }
    const bool dp = pair_ok(r.decision_pair), cp = pair_ok(r.closest_pair);
    std::fprintf(
        f, ",%.2f,%.2f,%.2f,%.2f,%s,%.2f,%.2f,%.2f,%.2f", dp ? mm(r.decision_now_m) : std::nan(""),
        dp ? mm(r.decision_predicted_m) : std::nan(""), band(r.decision_pair, false),
        band(r.decision_pair, true),
        cp ? oracle_.pair_name(static_cast<std::size_t>(r.closest_pair)) : "",
        cp ? mm(r.closest_now_m) : std::nan(""), cp ? mm(r.closest_predicted_m) : std::nan(""),
        band(r.closest_pair, false), band(r.closest_pair, true));
    std::fputc('\n', f);
  }
  if (std::fclose(f) != 0)
    return Error<TraceError>{TraceError::WriteFailed, trace_file_.string() + ": write failed"};
  return {};
}

MotionVerdict PredictiveMonitor::check_move(const wire::Move& move, const JointArray& q_start,
                                            JointArray* q_end) noexcept {
  MotionVerdict v;
  ++motion_checks_;
  if (q_end) *q_end = q_start;
  if (move.type != wire::MoveType::Joint && move.type != wire::MoveType::Linear) return v;
  motion::MoveRequest req;
  if (!auto_.resolve(move, q_start, req)) {
    v.allowed = false;
    std::snprintf(v.reason, sizeof v.reason, "instruction %u: target pose unreachable", move.id);
    ++motion_refused_;
    return v;
  }
  const motion::PlanStatus ps = auto_.plan_path(req, q_start, kMaxPathPoints - 1, path_);
  if (ps != motion::PlanStatus::Ok) {
    v.allowed = false;
    std::snprintf(v.reason, sizeof v.reason, "instruction %u: the controller would refuse it (%s)",
                  move.id, motion::to_string(ps));
    ++motion_refused_;
    return v;
  }
  if (q_end) *q_end = path_.points.back().q_rad;
  premotion_checker_.check(std::span<const PathPoint>(path_.points.data(), path_.points.size()),
                           swept_);
  if (!swept_.ok) {
    v.allowed = false;
    std::snprintf(v.reason, sizeof v.reason,
                  "instruction %u: geometry query failed (counts as a collision)", move.id);
    ++motion_refused_;
    return v;
  }
  // The earlier of a predicted violation and an unproven segment decides (fail safe), and the
  // reason names which of the two it is.
  const bool unproven_first = swept_.first_unproven_pair >= 0 &&
                              (swept_.first_violation_pair < 0 ||
                               swept_.first_unproven_sigma < swept_.first_violation_sigma);
  if (unproven_first) {
    const auto p = static_cast<std::size_t>(swept_.first_unproven_pair);
    v.allowed = false;
    std::snprintf(v.reason, sizeof v.reason,
                  "instruction %u: budget exhausted on pair %s from s=%.2f (%zu queries; smallest "
                  "sampled clearance %.1f mm)",
                  move.id, oracle_.pair_name(p), swept_.first_unproven_sigma, swept_.queries,
                  1e3 * swept_.pairs[p].min_sample_m);
    ++motion_refused_;
  } else if (swept_.first_violation_pair >= 0) {
    const auto p = static_cast<std::size_t>(swept_.first_violation_pair);
    const PairSweep& ps2 = swept_.pairs[p];
    v.allowed = false;
    // The smallest queried clearance when it is below d_low; otherwise only the certified
    // bound is (the swept bound between samples), which is no distance a user can read.
    if (ps2.min_sample_m < oracle_.d_low(p)) {
      std::snprintf(v.reason, sizeof v.reason,
                    "instruction %u: %s clearance %.1f mm < d_low %.1f mm at s=%.2f", move.id,
                    oracle_.pair_name(p), 1e3 * ps2.min_sample_m, 1e3 * oracle_.d_low(p),
                    swept_.first_violation_sigma);
    } else {
      std::snprintf(v.reason, sizeof v.reason,
                    "instruction %u: %s not proven above d_low %.1f mm from s=%.2f (smallest "
                    "sampled clearance %.1f mm)",
                    move.id, oracle_.pair_name(p), 1e3 * oracle_.d_low(p),
                    swept_.first_violation_sigma, 1e3 * ps2.min_sample_m);
    }
    ++motion_refused_;
  }
  return v;
}

MotionVerdict PredictiveMonitor::check_motion(const wire::MotionInstruction& instruction,
                                              const wire::RobotState& latest) noexcept {
  // The instruction runs after the current move: it starts at that move's destination.
  const bool busy = latest.motion.spec.type == wire::MoveType::Joint ||
                    latest.motion.spec.type == wire::MoveType::Linear;
  const JointArray start = busy ? latest.motion.q_dest_rad : latest.q_cmd_rad;
  return check_move(instruction.move, start);
}

void PredictiveMonitor::write_report(nlohmann::json& j) const {
  auto us = [](std::int64_t ns) { return static_cast<double>(ns) / 1000.0; };
  const nlohmann::json q = {{"p50", us(query_ns_.percentile_ns(0.5))},
                            {"p99", us(query_ns_.percentile_ns(0.99))},
                            {"max", us(query_ns_.max_ns())},
                            {"count", query_ns_.count()}};
  const nlohmann::json mpc = std::isfinite(min_predicted_m_)
                                 ? nlohmann::json(1e3 * min_predicted_m_)
                                 : nlohmann::json(nullptr);
  j["query_us"] = q;
  j["warnings"] = decider_.warnings();
  j["estops"] = decider_.estops();
  j["min_predicted_clearance_mm"] = mpc;
  j["monitor"] = {{"name", name()},
                  {"samples", samples_},
                  {"query_us", q},
                  {"warnings", decider_.warnings()},
                  {"speed_requests", decider_.speed_requests()},
                  {"estops", decider_.estops()},
                  {"query_failures", decider_.query_failures()},
                  {"min_predicted_clearance_mm", mpc},
                  {"budget_exhausted_samples", unproven_samples_},
                  {"motion_checks", motion_checks_},
                  {"motion_refused", motion_refused_},
                  {"pairs", oracle_.pair_count()}};
  j["horizon"] = {
      {"retry_periods", params_.horizon.retry_periods},
      {"max_retry_periods", params_.horizon.max_retry_periods},
      {"burst_window_s", static_cast<double>(params_.horizon.burst_window_ns) / 1e9},
      {"burst_decay_ms", static_cast<double>(params_.horizon.burst_decay_ns) / 1e6},
      {"max_burst", link_health_.max_burst()},
      {"max_retry_periods_used", max_retry_used_},
      {"widened_samples", widened_samples_},
      {"capped_samples", capped_samples_},
      {"rtt_tail_ms_max", rtt_tail_max_ns_ >= 0
                              ? nlohmann::json(static_cast<double>(rtt_tail_max_ns_) / 1e6)
                              : nlohmann::json(nullptr)}};
  if (!trace_file_.empty()) {
    j["trace"] = {{"file", trace_file_.string()},
                  {"rows", trace_rows_.size()},
                  {"dropped", trace_dropped_},
                  {"written", trace_written_}};
    if (!trace_error_.empty()) j["trace"]["error"] = trace_error_;
  }
}

Result<PredictiveSetup, Error<MonitorError>> make_predictive(
    const std::filesystem::path& cell_dir, const std::filesystem::path& params_file) {
  PredictiveSetup s;
  auto cell = cell::load_cell(cell_dir);
  if (!cell) return Error<MonitorError>{MonitorError::LoadFailed, cell.error().message};
  s.cell = std::make_unique<cell::CellModel>(std::move(cell.value()));
  auto params = load_watchdog_params(params_file, *s.cell);
  if (!params) return Error<MonitorError>{MonitorError::LoadFailed, params.error().message};
  auto scene = cell::scene_from_cell(*s.cell);
  if (!scene) return Error<MonitorError>{MonitorError::LoadFailed, scene.error().message};
  s.scene = std::make_unique<geometry::Scene>(std::move(scene.value()));
  s.scene->set_all_thresholds(params->default_d_low_m, params->default_d_high_m);
  for (const auto& t : params->pairs) {
    auto st = s.scene->set_link_pair_thresholds(t.link_a, t.link_b, t.d_low_m, t.d_high_m);
    if (!st) {
      return Error<MonitorError>{MonitorError::LoadFailed,
                                 params_file.string() + ": watchdog.pairs " + t.link_a + "/" +
                                     t.link_b + ": " + st.error().message};
    }
  }
  // A home pose in collision is an error at load (docs/cell.md, "Bring your own cell").
  if (auto home = geometry::check_start_pose(*s.scene, s.cell->home); !home) {
    return Error<MonitorError>{
        MonitorError::LoadFailed,
        s.cell->srdf_file.string() + ": the home pose is in collision: " + home.error().message};
  }
  s.oracle = std::make_unique<SceneOracle>(*s.scene);
  s.monitor = std::make_unique<PredictiveMonitor>(*s.cell, *params, *s.oracle);
  return s;
}

}  // namespace vigil::watchdog
