// AUTO prediction with the shared motion code (motion::plan / motion::predict / stopping).
#include "vigil/watchdog/auto_predictor.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "vigil/motion/move_planning.hpp"

namespace vigil::watchdog {

void append_point(PredictedPath& path, const PathPoint& p) noexcept {
  if (!path.points.push_back(p)) path.points.back() = p;
}

namespace {

bool same_key(const wire::Move& spec, const JointArray& q_a, const JointArray& q_b,
              const wire::Move& key_spec, const JointArray& key_a,
              const JointArray& key_b) noexcept {
  return spec == key_spec && q_a == key_a && q_b == key_b;
}

}  // namespace

motion::SpeedState AutoPredictor::speed_state(const wire::RobotState& st) const noexcept {
  motion::SpeedState speed;
  speed.monitor_cmd_pct = std::clamp(st.monitor_speed_cmd_pct, 0.0, 100.0);
  speed.monitor_pct = std::clamp(st.monitor_speed_slewed_pct, 0.0, 100.0);
  speed.hb_scale = std::clamp(st.heartbeat_scale, 0.0, 1.0);
  speed.hb_target = std::clamp(st.heartbeat_target, 0.0, 1.0);
  speed.slew_pct_per_s = limits_.monitor_slew_pct_per_s;
  speed.hb_ramp_down_per_s = limits_.hb_ramp_down_per_s;
  speed.hb_ramp_up_per_s = limits_.hb_ramp_up_per_s;
  return speed;
}

bool AutoPredictor::reconstruct(const wire::RobotState& st, motion::MoveState& move,
                                motion::SpeedState& speed) const noexcept {
  const wire::Move& spec = st.motion.spec;
  if (spec.type != wire::MoveType::Joint && spec.type != wire::MoveType::Linear) return false;
  if (!current_valid_ || !same_key(spec, st.motion.q_start_rad, st.motion.q_dest_rad,
                                   current_key_.spec, current_key_.q_a, current_key_.q_b)) {
    current_key_ = PlanKey{spec, st.motion.q_start_rad, st.motion.q_dest_rad};
    current_status_ = plan_current(st, current_plan_);
    current_valid_ = true;
  }
  if (current_status_ != motion::PlanStatus::Ok) return false;
  move = current_plan_;
  move.s = std::clamp(st.motion.path_s, 0.0, 1.0);
  move.sd = std::max(st.motion.path_sd_per_s, 0.0);
  move.q_rad = st.q_cmd_rad;
  move.stopping = st.motion.stopping || st.estop_latched || st.mode != wire::Mode::Auto;
  move.done = false;
  speed = speed_state(st);
  return true;
}

motion::PlanStatus AutoPredictor::plan_current(const wire::RobotState& st,
                                               motion::MoveState& move) const noexcept {
  // The move as the firmware started it: its joint destination resolved (published).
  wire::Move resolved = st.motion.spec;
  resolved.q_target_rad = st.motion.q_dest_rad;
  return motion::plan(motion::move_request(resolved, arm_), st.motion.q_start_rad, arm_,
                      limits_.motion, move);
}

bool AutoPredictor::resolve(const wire::Move& m, const JointArray& q_from,
                            motion::MoveRequest& req) const noexcept {
  req = motion::MoveRequest{};
  if (m.type != wire::MoveType::Joint && m.type != wire::MoveType::Linear) return false;
  // What the firmware does when it starts the move (motion::resolve_target, move_request).
  wire::Move resolved = m;
  if (m.cartesian_target &&
      !motion::resolve_target(m, q_from, arm_, limits_.motion, resolved.q_target_rad)) {
    return false;
  }
  req = motion::move_request(resolved, arm_);
  return true;
}

bool AutoPredictor::reconstruct_next(const wire::RobotState& st, const JointArray& q_from,
                                     NextMove& next) const noexcept {
  if (!next_valid_ ||
      !same_key(st.motion.next, q_from, q_from, next_key_.spec, next_key_.q_a, next_key_.q_b)) {
    next_key_ = PlanKey{st.motion.next, q_from, q_from};
    motion::MoveRequest req;
    next_resolved_ = resolve(st.motion.next, q_from, req);
    if (next_resolved_) next_status_ = motion::plan(req, q_from, arm_, limits_.motion, next_plan_);
    next_valid_ = true;
  }
  if (!next_resolved_ || next_status_ != motion::PlanStatus::Ok) return false;
  next.move = next_plan_;
  Scalar gap = std::max(st.motion.next_delay_s, 0.0);
  if (st.motion.spec.type == wire::MoveType::Delay) {
    gap += std::max(st.motion.spec.delay_s, 0.0) * (1.0 - std::clamp(st.motion.path_s, 0.0, 1.0));
  }
  next.gap_s = std::isfinite(gap) ? gap : 0.0;
  return true;
}

/// How many predicted cycles each part of a prediction covers.
struct PredictCycles {
  std::size_t react = 0;  ///< until an e-stop sent now takes effect
  std::size_t total = 0;  ///< reaction, braking and the warning look-ahead
  std::size_t cur = 0;    ///< of the current move
  std::size_t gap = 0;    ///< standstill before the next move
  std::size_t next = 0;   ///< of the next move
};

namespace {

std::size_t cycles_for(Scalar t, Scalar dt) noexcept {
  return static_cast<std::size_t>(
      std::clamp(std::ceil(std::max(t, 0.0) / dt), 0.0, static_cast<Scalar>(kMaxPredictCycles)));
}

bool is_current(const motion::MoveState& move) noexcept {
  return move.kind == motion::MoveKind::Joint || move.kind == motion::MoveKind::Linear;
}

/// Horizon: reaction, braking from the faster of this move's speed and the next move's
/// cruise, and the warning look-ahead.
PredictCycles horizon_cycles(const PredictRequest& r, Scalar dt, Scalar bf) noexcept {
  const motion::MoveState& move = *r.move;
  const bool current = is_current(move);
  const Scalar stop_time_cur =
      current && move.stop_decel > 0.0 ? move.sd / (move.stop_decel * bf) : 0.0;
  const Scalar stop_time_next =
      r.next && r.next->move.stop_decel > 0.0
          ? r.next->move.v_max * r.speed->scale() / (r.next->move.stop_decel * bf)
          : 0.0;
  PredictCycles n;
  n.react = cycles_for(r.reaction_s, dt);
  n.total =
      std::max<std::size_t>(1, cycles_for(r.reaction_s + std::max(stop_time_cur, stop_time_next) +
                                              std::max(r.lookahead_s, 0.0),
                                          dt));
  return n;
}

/// A monitor-speed reduction brakes at the slower of the profile's decel and the monitor
/// slew (times a safety factor).
Scalar slow_decel(const motion::MoveState& m, const motion::SpeedState& sp,
                  Scalar slow_factor) noexcept {
  return std::clamp(slow_factor, 0.05, 1.0) *
         std::min(m.decel, m.v_max * sp.hb_scale * sp.slew_pct_per_s / 100.0);
}

}  // namespace

void AutoPredictor::step_moves(const PredictRequest& r, PredictCycles& n,
                               motion::SpeedState& sp) noexcept {
  const Scalar dt = this->dt();
  const bool current = is_current(*r.move);
  n.cur =
      current ? current_memo_.predict(*r.move, *r.speed, arm_, dt, scratch_.data(), n.total) : 0;
  // Across the end of the move: standstill for the gap, then the next move from rest.
  sp = *r.speed;
  const bool reaches_end =
      !current || (n.cur > 0 && scratch_[n.cur - 1].status == motion::StepStatus::Done);
  if (r.next && reaches_end && n.cur < n.total) {
    for (std::size_t i = 0; i < n.cur; ++i) sp.step(dt);
    // The firmware ends a DELAY once s >= 1 - 1e-9 (motion::step): a gap of a whole number of
    // cycles (e.g. the rest of a running DELAY) must not round up to one cycle more.
    n.gap = std::min(cycles_for(r.next->gap_s - 1e-9 * dt, dt), n.total - n.cur);
    for (std::size_t i = 0; i < n.gap; ++i) sp.step(dt);
    if (n.cur + n.gap < n.total) {
      n.next = next_memo_.predict(r.next->move, sp, arm_, dt, scratch_.data() + n.cur,
                                  n.total - n.cur - n.gap);
    }
  }
}

void AutoPredictor::current_context(const PredictRequest& r, const PredictCycles& n, Scalar bf,
                                    MotionContext& c) const noexcept {
  const motion::MoveState& move = *r.move;
  const motion::SpeedState& speed = *r.speed;
  const bool current = is_current(move);
  const Scalar s0 = current ? move.s : 0.0;
  c.speed = current ? move.sd : 0.0;
  c.estop_decel = current ? move.stop_decel * bf : 1.0;
  c.reaction_s = r.reaction_s;
  // Stop distance of the current move: nominal for the reaction, then the controlled stop.
  if (current) {
    Scalar s_react = s0, sd_react = move.sd;
    if (n.react > 0 && n.cur > 0) {
      const std::size_t i = std::min(n.react, n.cur) - 1;
      s_react = scratch_[i].s;
      sd_react = scratch_[i].sd;
    }
    motion::MoveState at_react = move;
    at_react.s = s_react;
    at_react.sd = sd_react;
    const motion::StopEstimate stop = motion::stopping(at_react, dt());
    c.stop_distance = (s_react - s0) + stop.distance / bf;
    // Speed law units: path speed per % of monitor speed.
    c.speed_per_pct = move.v_max * speed.hb_scale / 100.0;
    c.slow_decel = slow_decel(move, speed, r.slow_factor);
  }
  c.monitor_pct = speed.monitor_pct * speed.hb_scale;
  c.monitor_cmd_pct = speed.monitor_cmd_pct;
}

void AutoPredictor::next_context(const PredictRequest& r, const PredictCycles& n, Scalar bf,
                                 const motion::SpeedState& sp, PredictedPath& out) const noexcept {
  out.has_next = true;
  out.next_sigma0 = is_current(*r.move) ? 1.0 - r.move->s : 0.0;
  MotionContext& x = out.next_ctx;
  const motion::MoveState& nm = r.next->move;
  x.sigma_origin = out.next_sigma0;
  x.reaction_s = r.reaction_s;
  x.estop_decel = nm.stop_decel * bf;
  // If an e-stop sent now takes effect only inside the next move, it stops there.
  const std::size_t first_next = n.cur + n.gap;
  if (n.react > first_next) {
    const std::size_t i = std::min(n.react - first_next, n.next) - 1;
    motion::MoveState at = nm;
    at.s = scratch_[n.cur + i].s;
    at.sd = scratch_[n.cur + i].sd;
    x.stop_distance = at.s + motion::stopping(at, dt()).distance / bf;
    x.speed = at.sd;
  }
  x.speed_per_pct = nm.v_max * sp.hb_scale / 100.0;
  x.slow_decel = slow_decel(nm, sp, r.slow_factor);
  x.monitor_pct = out.ctx.monitor_pct;
  x.monitor_cmd_pct = out.ctx.monitor_cmd_pct;
}

void AutoPredictor::subsample(const PredictRequest& r, const PredictCycles& n,
                              PredictedPath& out) const noexcept {
  // Every step_s, and never more than kMaxPathPoints.
  const Scalar s0 = is_current(*r.move) ? r.move->s : 0.0;
  const std::size_t total = n.cur + n.next;
  const auto stride_t = static_cast<std::size_t>(std::max(1.0, std::round(r.step_s / dt())));
  const std::size_t stride =
      std::max(stride_t, (total + kMaxPathPoints - 2) / (kMaxPathPoints - 1));
  for (std::size_t i = 0; i < total; ++i) {
    const bool in_next = i >= n.cur;
    const bool last = i + 1 == total || i + 1 == n.cur;  // keep each move's last point
    if ((i + 1) % stride != 0 && !last) continue;
    // A failing step: the controller stops there (fault), nothing follows.
    if (scratch_[i].status == motion::StepStatus::Unreachable ||
        scratch_[i].status == motion::StepStatus::JointLimit)
      break;
    const Scalar sigma = in_next ? out.next_sigma0 + scratch_[i].s : scratch_[i].s - s0;
    append_point(out, PathPoint{scratch_[i].q_rad, sigma});
  }
}

void AutoPredictor::predict(const PredictRequest& r, PredictedPath& out) noexcept {
  out.points.clear();
  out.has_next = false;
  out.next_sigma0 = 0.0;
  out.next_ctx = MotionContext{};
  append_point(out, PathPoint{r.q_now, 0.0});
  const Scalar bf = std::clamp(r.brake_factor, 0.05, 1.0);
  PredictCycles n = horizon_cycles(r, dt(), bf);
  motion::SpeedState sp;
  step_moves(r, n, sp);
  current_context(r, n, bf, out.ctx);
  if (n.next > 0) next_context(r, n, bf, sp, out);
  subsample(r, n, out);
}

motion::PlanStatus AutoPredictor::plan_path(const motion::MoveRequest& req,
                                            const JointArray& q_start, std::size_t n,
                                            PredictedPath& out,
                                            motion::MoveState* state_out) const noexcept {
  out.points.clear();
  motion::MoveState st;
  const motion::PlanStatus ps = motion::plan(req, q_start, arm_, limits_.motion, st);
  if (state_out) *state_out = st;
  if (ps != motion::PlanStatus::Ok) return ps;
  n = std::clamp<std::size_t>(n, 1, kMaxPathPoints - 1);
  JointArray seed = q_start;
  append_point(out, PathPoint{q_start, 0.0});
  for (std::size_t i = 1; i <= n; ++i) {
    const Scalar s = static_cast<Scalar>(i) / static_cast<Scalar>(n);
    JointArray q{};
    if (!motion::joints_at(st, arm_, s, seed, q)) return motion::PlanStatus::Unreachable;
    append_point(out, PathPoint{q, s});
    seed = q;
  }
  return motion::PlanStatus::Ok;
}

}  // namespace vigil::watchdog
