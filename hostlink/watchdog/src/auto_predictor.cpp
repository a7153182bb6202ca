// AUTO prediction with the shared motion code (motion::plan / motion::predict / stopping).
#include "vigil/watchdog/auto_predictor.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::watchdog {

void append_point(PredictedPath& path, const PathPoint& p) noexcept {
  if (!path.points.push_back(p)) path.points.back() = p;
}

bool AutoPredictor::reconstruct(const wire::RobotState& st, motion::MoveState& move,
                                motion::SpeedState& speed) const noexcept {
  const wire::Move& spec = st.motion.spec;
  if (spec.type != wire::MoveType::Joint && spec.type != wire::MoveType::Linear) return false;
  motion::MoveRequest req;
  req.kind = spec.type == wire::MoveType::Joint ? motion::MoveKind::Joint : motion::MoveKind::Linear;
  req.q_dest_rad = st.motion.q_dest_rad;
  req.speed_pct = spec.speed_pct;
  req.accel_pct = spec.accel_pct;
  req.decel_pct = spec.decel_pct;
  if (spec.cartesian_target) {
    const Quat r = Quat(spec.quat_target_wxyz[0], spec.quat_target_wxyz[1], spec.quat_target_wxyz[2],
                        spec.quat_target_wxyz[3]).normalized();
    req.T_world_tool_dest.linear() = r.toRotationMatrix();
    req.T_world_tool_dest.translation() = Vec3(spec.p_target_m[0], spec.p_target_m[1], spec.p_target_m[2]);
  } else {
    req.T_world_tool_dest = arm_.tool_pose(motion::arm_part(st.motion.q_dest_rad));
  }
  if (motion::plan(req, st.motion.q_start_rad, arm_, limits_.motion, move) != motion::PlanStatus::Ok) return false;
  move.s = std::clamp(st.motion.path_s, 0.0, 1.0);
  move.sd = std::max(st.motion.path_sd_per_s, 0.0);
  move.q_rad = st.q_cmd_rad;
  move.stopping = st.estop_latched || st.mode != wire::Mode::Auto;
  move.done = false;
  speed = motion::SpeedState{};
  speed.monitor_cmd_pct = st.monitor_speed_cmd_pct;
  speed.hb_scale = std::clamp(st.heartbeat_scale, 0.0, 1.0);
  speed.hb_target = speed.hb_scale;
  speed.monitor_pct = speed.hb_scale > 1e-9 ? st.monitor_speed_eff_pct / speed.hb_scale : st.monitor_speed_cmd_pct;
  speed.slew_pct_per_s = limits_.monitor_slew_pct_per_s;
  return true;
}

void AutoPredictor::predict(const motion::MoveState& move, const motion::SpeedState& speed,
                            const JointArray& q_now, Scalar reaction_s, Scalar lookahead_s,
                            Scalar brake_factor, Scalar slow_factor, Scalar step_s,
                            PredictedPath& out) noexcept {
  out.points.clear();
  const Scalar dt = this->dt();
  const Scalar s0 = move.s;
  append_point(out, PathPoint{q_now, 0.0});
  MotionContext& c = out.ctx;
  c.speed = move.sd;
  const Scalar bf = std::clamp(brake_factor, 0.05, 1.0);
  c.estop_decel = move.stop_decel * bf;
  // Reaction phase on the nominal profile, then the controller's controlled stop.
  const auto n_react = static_cast<std::size_t>(std::clamp(std::ceil(reaction_s / dt), 0.0, static_cast<Scalar>(kMaxPredictCycles)));
  Scalar s_react = s0, sd_react = move.sd;
  std::size_t n = 0;
  const Scalar stop_time_guess = move.stop_decel > 0.0 ? move.sd / (move.stop_decel * bf) : 0.0;
  const Scalar horizon_s = reaction_s + stop_time_guess + std::max(lookahead_s, 0.0);
  const auto n_total = static_cast<std::size_t>(std::clamp(std::ceil(horizon_s / dt), 1.0, static_cast<Scalar>(kMaxPredictCycles)));
  n = motion::predict(move, speed, arm_, dt, scratch_.data(), n_total);
  if (n_react > 0 && n > 0) {
    const std::size_t i = std::min(n_react, n) - 1;
    s_react = scratch_[i].s;
    sd_react = scratch_[i].sd;
  }
  motion::MoveState at_react = move;
  at_react.s = s_react;
  at_react.sd = sd_react;
  const motion::StopEstimate stop = motion::stopping(at_react, dt);
  c.stop_distance = (s_react - s0) + stop.distance / bf;
  c.reaction_s = reaction_s;
  // Speed law units: path speed per % of monitor speed; a monitor-speed reduction brakes at
  // the slower of the profile's decel and the monitor slew (times a safety factor).
  const Scalar scale_per_pct = speed.hb_scale / 100.0;
  c.speed_per_pct = move.v_max * scale_per_pct;
  c.slow_decel = std::clamp(slow_factor, 0.05, 1.0) *
                 std::min(move.decel, move.v_max * speed.hb_scale * speed.slew_pct_per_s / 100.0);
  c.monitor_pct = speed.monitor_pct * speed.hb_scale;
  c.monitor_cmd_pct = speed.monitor_cmd_pct;
  // Subsample the predicted cycles: every step_s, and never more than kMaxPathPoints.
  const auto stride_t = static_cast<std::size_t>(std::max(1.0, std::round(step_s / dt)));
  const std::size_t stride = std::max(stride_t, (n + kMaxPathPoints - 2) / (kMaxPathPoints - 1));
  for (std::size_t i = 0; i < n; ++i) {
    const bool last = i + 1 == n;
    if ((i + 1) % stride != 0 && !last) continue;
    if (scratch_[i].status == motion::StepStatus::Unreachable || scratch_[i].status == motion::StepStatus::JointLimit) break;
    append_point(out, PathPoint{scratch_[i].q_rad, scratch_[i].s - s0});
  }
}

motion::PlanStatus AutoPredictor::plan_path(const motion::MoveRequest& req, const JointArray& q_start,
                                            std::size_t n, PredictedPath& out,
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
