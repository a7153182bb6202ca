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
  return std::memcmp(&spec, &key_spec, sizeof spec) == 0 &&
         std::memcmp(q_a.data(), key_a.data(), sizeof q_a) == 0 &&
         std::memcmp(q_b.data(), key_b.data(), sizeof q_b) == 0;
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

void AutoPredictor::predict(const motion::MoveState& move, const motion::SpeedState& speed,
                            const JointArray& q_now, Scalar reaction_s, Scalar lookahead_s,
                            Scalar brake_factor, Scalar slow_factor, Scalar step_s,
                            PredictedPath& out, const NextMove* next) noexcept {
  out.points.clear();
  out.has_next = false;
  out.next_sigma0 = 0.0;
  out.next_ctx = MotionContext{};
  const Scalar dt = this->dt();
  const bool current =
      move.kind == motion::MoveKind::Joint || move.kind == motion::MoveKind::Linear;
  const Scalar s0 = current ? move.s : 0.0;
  append_point(out, PathPoint{q_now, 0.0});
  MotionContext& c = out.ctx;
  c.speed = current ? move.sd : 0.0;
  const Scalar bf = std::clamp(brake_factor, 0.05, 1.0);
  c.estop_decel = current ? move.stop_decel * bf : 1.0;
  c.reaction_s = reaction_s;
  const auto cycles = [dt](Scalar t) {
    return static_cast<std::size_t>(
        std::clamp(std::ceil(std::max(t, 0.0) / dt), 0.0, static_cast<Scalar>(kMaxPredictCycles)));
  };
  // Horizon: reaction, braking from the faster of this move's speed and the next move's
  // cruise, and the warning look-ahead.
  const Scalar stop_time_cur =
      current && move.stop_decel > 0.0 ? move.sd / (move.stop_decel * bf) : 0.0;
  const Scalar stop_time_next =
      next && next->move.stop_decel > 0.0
          ? next->move.v_max * speed.scale() / (next->move.stop_decel * bf)
          : 0.0;
  const std::size_t n_react = cycles(reaction_s);
  const std::size_t n_total = std::max<std::size_t>(
      1, cycles(reaction_s + std::max(stop_time_cur, stop_time_next) + std::max(lookahead_s, 0.0)));
  const std::size_t n_cur =
      current ? current_memo_.predict(move, speed, arm_, dt, scratch_.data(), n_total) : 0;

  // Across the end of the move: standstill for the gap, then the next move from rest.
  std::size_t n_gap = 0, n_next = 0;
  motion::SpeedState sp = speed;
  const bool reaches_end =
      !current || (n_cur > 0 && scratch_[n_cur - 1].status == motion::StepStatus::Done);
  if (next && reaches_end && n_cur < n_total) {
    for (std::size_t i = 0; i < n_cur; ++i) sp.step(dt);
    // The firmware ends a DELAY once s >= 1 - 1e-9 (motion::step): a gap of a whole number of
    // cycles (e.g. the rest of a running DELAY) must not round up to one cycle more.
    n_gap = std::min(cycles(next->gap_s - 1e-9 * dt), n_total - n_cur);
    for (std::size_t i = 0; i < n_gap; ++i) sp.step(dt);
    if (n_cur + n_gap < n_total) {
      n_next = next_memo_.predict(next->move, sp, arm_, dt, scratch_.data() + n_cur,
                                  n_total - n_cur - n_gap);
    }
  }

  // Stop distance of the current move: nominal for the reaction, then the controlled stop.
  if (current) {
    Scalar s_react = s0, sd_react = move.sd;
    if (n_react > 0 && n_cur > 0) {
      const std::size_t i = std::min(n_react, n_cur) - 1;
      s_react = scratch_[i].s;
      sd_react = scratch_[i].sd;
    }
    motion::MoveState at_react = move;
    at_react.s = s_react;
    at_react.sd = sd_react;
    const motion::StopEstimate stop = motion::stopping(at_react, dt);
    c.stop_distance = (s_react - s0) + stop.distance / bf;
    // Speed law units: path speed per % of monitor speed; a monitor-speed reduction brakes at
    // the slower of the profile's decel and the monitor slew (times a safety factor).
    c.speed_per_pct = move.v_max * speed.hb_scale / 100.0;
    c.slow_decel = std::clamp(slow_factor, 0.05, 1.0) *
                   std::min(move.decel, move.v_max * speed.hb_scale * speed.slew_pct_per_s / 100.0);
  }
  c.monitor_pct = speed.monitor_pct * speed.hb_scale;
  c.monitor_cmd_pct = speed.monitor_cmd_pct;

  if (n_next > 0) {
    out.has_next = true;
    out.next_sigma0 = current ? 1.0 - s0 : 0.0;
    MotionContext& x = out.next_ctx;
    const motion::MoveState& nm = next->move;
    x.sigma_origin = out.next_sigma0;
    x.reaction_s = reaction_s;
    x.estop_decel = nm.stop_decel * bf;
    // If an e-stop sent now takes effect only inside the next move, it stops there.
    const std::size_t first_next = n_cur + n_gap;
    if (n_react > first_next) {
      const std::size_t i = std::min(n_react - first_next, n_next) - 1;
      motion::MoveState at = nm;
      at.s = scratch_[n_cur + i].s;
      at.sd = scratch_[n_cur + i].sd;
      x.stop_distance = at.s + motion::stopping(at, dt).distance / bf;
      x.speed = at.sd;
    }
    x.speed_per_pct = nm.v_max * sp.hb_scale / 100.0;
    x.slow_decel = std::clamp(slow_factor, 0.05, 1.0) *
                   std::min(nm.decel, nm.v_max * sp.hb_scale * sp.slew_pct_per_s / 100.0);
    x.monitor_pct = c.monitor_pct;
    x.monitor_cmd_pct = c.monitor_cmd_pct;
  }

  // Subsample the predicted cycles: every step_s, and never more than kMaxPathPoints.
  const std::size_t n = n_cur + n_next;
  const auto stride_t = static_cast<std::size_t>(std::max(1.0, std::round(step_s / dt)));
  const std::size_t stride = std::max(stride_t, (n + kMaxPathPoints - 2) / (kMaxPathPoints - 1));
  for (std::size_t i = 0; i < n; ++i) {
    const bool in_next = i >= n_cur;
    const bool last = i + 1 == n || i + 1 == n_cur;  // keep each move's last point
    if ((i + 1) % stride != 0 && !last) continue;
    // A failing step: the controller stops there (fault), nothing follows.
    if (scratch_[i].status == motion::StepStatus::Unreachable ||
        scratch_[i].status == motion::StepStatus::JointLimit)
      break;
    const Scalar sigma = in_next ? out.next_sigma0 + scratch_[i].s : scratch_[i].s - s0;
    append_point(out, PathPoint{scratch_[i].q_rad, sigma});
  }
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
