// Move planning and execution (eq. 1 joint interpolation, eq. 2 straight line + slerp).
#include "vigil/motion/move.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

namespace vigil::motion {

namespace {

using Vec6 = Eigen::Matrix<Scalar, 6, 1>;
using Mat6 = Eigen::Matrix<Scalar, 6, 6>;

bool valid_pct(Scalar p) noexcept { return std::isfinite(p) && p > 0.0 && p <= 100.0; }

Scalar approach(Scalar v, Scalar target, Scalar up, Scalar down) noexcept {
  if (target > v) return std::min(target, v + up);
  return std::max(target, v - down);
}

Quat to_quat(const std::array<Scalar, 4>& wxyz) noexcept {
  return Quat(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
}

/// dq/ds of the arm on a Linear move at joints q (Jacobian solve). False when singular.
bool line_rate(const MoveState& st, const kinematics::ArmKinematics& arm, const JointArray& q,
               Vec6& dqds) noexcept {
  const Mat6 J = arm.jacobian(arm_part(q));
  Vec6 x;
  x << st.p_delta_m[0], st.p_delta_m[1], st.p_delta_m[2], st.angle_rad * st.axis[0],
      st.angle_rad * st.axis[1], st.angle_rad * st.axis[2];
  const Eigen::PartialPivLU<Mat6> lu(J);
  if (!(std::fabs(lu.determinant()) > 1e-12)) return false;
  dqds = lu.solve(x);
  return dqds.allFinite();
}

/// Joint that the linear extrapolation q + dqds * ds would push beyond its limits, or -1.
int limit_joint(const kinematics::ArmKinematics& arm, const JointArray& q, const Vec6& dqds,
                Scalar ds) noexcept {
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    const Scalar qn = q[j] + dqds[static_cast<Eigen::Index>(j)] * ds;
    if (qn > arm.q_max[j] || qn < arm.q_min[j]) return static_cast<int>(j);
  }
  return -1;
}

/// Failure detail of an IK step from q (ok at s0) to s1.
StepStatus classify_failure(const MoveState& st, const kinematics::ArmKinematics& arm,
                            const JointArray& q, Scalar ds, kinematics::IkStatus ik,
                            int* fail_joint) noexcept {
  Vec6 dqds;
  int j = -1;
  if (line_rate(st, arm, q, dqds)) {
    // Look a little beyond: the joint that runs out first.
    j = limit_joint(arm, q, dqds, std::max(ds, 1e-6) * 2.0);
  }
  if (fail_joint) *fail_joint = j;
  if (j >= 0 || ik == kinematics::IkStatus::OutOfLimits) return StepStatus::JointLimit;
  return StepStatus::Unreachable;
}

/// Path speed and path accel limits of a move: the tightest of its parts (1/s, 1/s^2).
struct PathLimits {
  Scalar v = kNoEnd;
  Scalar a = kNoEnd;

  /// A part that moves by len at most at v_part and a_part (in the units of len).
  void add(Scalar len, Scalar v_part, Scalar a_part) noexcept {
    if (!(len > 1e-12)) return;
    v = std::min(v, v_part / len);
    a = std::min(a, a_part / len);
  }
};

/// A move of req.kind at rest at q_now: what every plan starts from.
MoveState initial_state(const MoveRequest& req, const JointArray& q_now,
                        const MotionLimits& lim) noexcept {
  MoveState st;
  st.kind = req.kind;
  st.dof = static_cast<std::uint8_t>(std::min(lim.dof, kMaxJoints));
  st.table_index = static_cast<std::int8_t>(lim.table_index >= static_cast<int>(kArmJoints) &&
                                                    lim.table_index < static_cast<int>(st.dof)
                                                ? lim.table_index
                                                : -1);
  st.q_start_rad = q_now;
  st.q_rad = q_now;
  st.q_dest_rad = q_now;
  st.qd_max_rad_s = lim.qd_max_rad_s;
  st.max_joint_step_rad = lim.max_joint_step_rad;
  return st;
}

/// Percentages in (0, 100] and finite joints: what a Joint or Linear move needs.
bool valid_motion(const MoveRequest& req, const JointArray& q_now, const MotionLimits& lim,
                  std::size_t dof) noexcept {
  if (!valid_pct(req.speed_pct) || !valid_pct(req.accel_pct) || !valid_pct(req.decel_pct) ||
      !valid_pct(std::max(lim.stop_decel_pct, 1e-9))) {
    return false;
  }
  for (std::size_t j = 0; j < dof; ++j) {
    if (!std::isfinite(req.q_dest_rad[j]) || !std::isfinite(q_now[j])) return false;
  }
  return true;
}

/// The line of eq. 2 from the tool pose at q_now to the requested pose (and the table joint),
/// with the limits it sets. False when the requested pose is not finite.
bool set_line(const MoveRequest& req, const JointArray& q_now, const kinematics::ArmKinematics& arm,
              const MotionLimits& lim, MoveState& st, PathLimits& path) noexcept {
  const Iso3 T0 = arm.tool_pose(arm_part(q_now));
  const Iso3& T1 = req.T_world_tool_dest;
  if (!T1.matrix().allFinite()) return false;
  const Quat q0(T0.rotation());
  Quat q1(T1.rotation());
  q1.normalize();
  const Vec3 p0 = T0.translation();
  const Vec3 dp = T1.translation() - p0;
  Quat rel = q1 * q0.conjugate();
  rel.normalize();
  if (rel.w() < 0.0) rel.coeffs() = -rel.coeffs();
  const Scalar vn = rel.vec().norm();
  Vec3 axis = Vec3::UnitX();
  Scalar angle = 0.0;
  if (vn > 1e-15) {
    axis = rel.vec() / vn;
    angle = 2.0 * std::atan2(vn, rel.w());
  }
  for (int i = 0; i < 3; ++i) {
    st.p_start_m[static_cast<std::size_t>(i)] = p0[i];
    st.p_delta_m[static_cast<std::size_t>(i)] = dp[i];
    st.axis[static_cast<std::size_t>(i)] = axis[i];
  }
  st.quat_start_wxyz = {q0.w(), q0.x(), q0.y(), q0.z()};
  st.angle_rad = angle;
  path.add(dp.norm(), lim.linear_speed_max_m_s, lim.linear_accel_max_m_s2);
  path.add(angle, lim.angular_speed_max_rad_s, lim.angular_accel_max_rad_s2);
  if (st.table_index >= 0) {
    const auto t = static_cast<std::size_t>(static_cast<unsigned char>(st.table_index));
    st.q_dest_rad[t] = req.q_dest_rad[t];
    path.add(std::fabs(req.q_dest_rad[t] - q_now[t]), lim.qd_max_rad_s[t], lim.qdd_max_rad_s2[t]);
  }
  return true;
}

/// Checks the line before moving: IK chained from q_now at kLinePlanSamples points. On success
/// the arm joints at the end are the destination.
PlanStatus check_line(const kinematics::ArmKinematics& arm, const JointArray& q_now, MoveState& st,
                      int* fail_joint) noexcept {
  JointArray seed = q_now;
  JointArray q = q_now;
  for (int i = 1; i <= kLinePlanSamples; ++i) {
    const Scalar s = static_cast<Scalar>(i) / kLinePlanSamples;
    ArmJoints qa{};
    kinematics::IkStatus ik = kinematics::IkStatus::Unreachable;
    if (!arm.solve_nearest(line_pose(st, s), arm_part(seed), qa, &ik)) {
      const StepStatus f = classify_failure(st, arm, seed, 1.0 / kLinePlanSamples, ik, fail_joint);
      return f == StepStatus::JointLimit ? PlanStatus::JointLimit : PlanStatus::Unreachable;
    }
    for (std::size_t j = 0; j < kArmJoints; ++j) q[j] = qa[j];
    seed = q;
  }
  for (std::size_t j = 0; j < kArmJoints; ++j) st.q_dest_rad[j] = q[j];
  return PlanStatus::Ok;
}

/// A delay runs with time unless it is held (a held delay does not run down).
StepStatus step_delay(MoveState& st, Scalar dt_s) noexcept {
  st.sd = 0.0;
  if (st.stopping) return StepStatus::Moving;
  st.s = std::min(1.0, st.s + dt_s / st.delay_s);
  // Cycle count of the delay: ceil(delay / dt) (tolerant to rounding of s).
  if (st.s >= 1.0 - 1e-9) {
    st.s = 1.0;
    st.done = true;
    return StepStatus::Done;
  }
  return StepStatus::Moving;
}

/// Eq. 1 at the s the profile reaches this cycle.
StepStatus step_joint(MoveState& st, PathState ps, Scalar target, Scalar decel,
                      Scalar dt_s) noexcept {
  const bool end = profile_step(ps, target, st.accel, decel, dt_s, 1.0);
  st.s = ps.s;
  st.sd = ps.sd;
  for (std::size_t j = 0; j < st.dof; ++j) {
    st.q_rad[j] =
        end ? st.q_dest_rad[j] : st.q_start_rad[j] + st.s * (st.q_dest_rad[j] - st.q_start_rad[j]);
  }
  if (end) st.done = true;
  return end ? StepStatus::Done : StepStatus::Moving;
}

/// Path speed at which the joint speed limits hold to first order (dq/ds from the Jacobian).
Scalar joint_speed_bound(const MoveState& st, const Vec6& dqds) noexcept {
  Scalar v_joint = kNoEnd;
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    const Scalar r = std::fabs(dqds[static_cast<Eigen::Index>(j)]);
    if (r > 1e-12) v_joint = std::min(v_joint, st.qd_max_rad_s[j] / r);
  }
  return v_joint;
}

/// IK of the line at ps.s from st.q_rad. The Jacobian bound is a linearisation: check the
/// actual joint step and shorten the step (bounded, 3 tries) until every joint is within its
/// speed limit. False when IK fails or a joint jumps by more than max_joint_step_rad.
bool solve_line_step(const MoveState& st, const kinematics::ArmKinematics& arm, PathState& ps,
                     Scalar s_old, bool end, Scalar dt_s, ArmJoints& qa,
                     kinematics::IkStatus& ik) noexcept {
  bool ok = false;
  for (int attempt = 0; attempt < 4; ++attempt) {
    ok = arm.solve_nearest(line_pose(st, ps.s), arm_part(st.q_rad), qa, &ik);
    if (!ok) break;
    Scalar ratio = 0.0;
    for (std::size_t j = 0; j < kArmJoints; ++j) {
      const Scalar dq = std::fabs(qa[j] - st.q_rad[j]);
      if (dq > st.max_joint_step_rad) ok = false;
      ratio = std::max(ratio, dq / (st.qd_max_rad_s[j] * dt_s));
    }
    if (!ok || ratio <= 1.0 || end || attempt == 3) break;
    ps.sd = (ps.s - s_old) / dt_s / ratio * (1.0 - 1e-12);
    ps.s = s_old + ps.sd * dt_s;
  }
  return ok;
}

/// Eq. 2 at the s the profile reaches this cycle, path speed bounded by the joint speed limits.
StepStatus step_line(MoveState& st, const kinematics::ArmKinematics& arm, PathState ps,
                     Scalar target, Scalar decel, Scalar dt_s, int* fail_joint) noexcept {
  Vec6 dqds;
  if (!line_rate(st, arm, st.q_rad, dqds)) {
    st.sd = 0.0;
    if (fail_joint) *fail_joint = -1;
    return StepStatus::Unreachable;
  }
  const Scalar v_joint = joint_speed_bound(st, dqds);
  if (v_joint < kSingularSpeedFraction * st.v_max) {  // crawling into a singularity
    st.sd = 0.0;
    return StepStatus::Unreachable;
  }
  target = std::min(target, v_joint);
  const Scalar s_old = st.s;
  bool end = profile_step(ps, target, st.accel, decel, dt_s, 1.0);
  if (!end && ps.sd > v_joint) {  // the limit fell faster than decel allows: joint limit wins
    ps.sd = v_joint;
    ps.s = s_old + v_joint * dt_s;
  }
  if (ps.s == s_old) {  // standstill (held): nothing to solve
    st.sd = ps.sd;
    return StepStatus::Moving;
  }
  ArmJoints qa{};
  kinematics::IkStatus ik = kinematics::IkStatus::Unreachable;
  if (!solve_line_step(st, arm, ps, s_old, end, dt_s, qa, ik)) {
    const StepStatus f = classify_failure(st, arm, st.q_rad, ps.s - s_old, ik, fail_joint);
    st.sd = 0.0;
    return f;
  }
  st.s = ps.s;
  st.sd = ps.sd;
  for (std::size_t j = 0; j < kArmJoints; ++j) st.q_rad[j] = qa[j];
  if (st.table_index >= 0) {
    const auto t = static_cast<std::size_t>(static_cast<unsigned char>(st.table_index));
    st.q_rad[t] =
        end ? st.q_dest_rad[t] : st.q_start_rad[t] + st.s * (st.q_dest_rad[t] - st.q_start_rad[t]);
  }
  if (end) st.done = true;
  return end ? StepStatus::Done : StepStatus::Moving;
}

}  // namespace

const char* to_string(PlanStatus s) noexcept {
  switch (s) {
    case PlanStatus::Ok:
      return "ok";
    case PlanStatus::Invalid:
      return "invalid move";
    case PlanStatus::Unreachable:
      return "unreachable";
    case PlanStatus::JointLimit:
      return "joint limit";
  }
  return "unknown";
}

const char* to_string(StepStatus s) noexcept {
  switch (s) {
    case StepStatus::Moving:
      return "moving";
    case StepStatus::Done:
      return "done";
    case StepStatus::Unreachable:
      return "unreachable";
    case StepStatus::JointLimit:
      return "joint limit";
  }
  return "unknown";
}

void SpeedState::step(Scalar dt_s) noexcept {
  const Scalar cmd = std::isfinite(monitor_cmd_pct) ? std::clamp(monitor_cmd_pct, 0.0, 100.0) : 0.0;
  const Scalar slew = std::max(slew_pct_per_s, 0.0) * dt_s;
  monitor_pct = approach(monitor_pct, cmd, slew, slew);
  const Scalar tgt = std::isfinite(hb_target) ? std::clamp(hb_target, 0.0, 1.0) : 0.0;
  hb_scale = approach(hb_scale, tgt, std::max(hb_ramp_up_per_s, 0.0) * dt_s,
                      std::max(hb_ramp_down_per_s, 0.0) * dt_s);
}

Scalar SpeedState::scale() const noexcept {
  const Scalar v = monitor_pct / 100.0 * hb_scale;
  return std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0;
}

Iso3 line_pose(const MoveState& st, Scalar s) noexcept {
  Iso3 T = Iso3::Identity();
  const Vec3 axis(st.axis[0], st.axis[1], st.axis[2]);
  const Quat q0 = to_quat(st.quat_start_wxyz);
  const Quat qs = Quat(Eigen::AngleAxis<Scalar>(s * st.angle_rad, axis)) * q0;
  T.linear() = qs.toRotationMatrix();
  T.translation() =
      Vec3(st.p_start_m[0] + s * st.p_delta_m[0], st.p_start_m[1] + s * st.p_delta_m[1],
           st.p_start_m[2] + s * st.p_delta_m[2]);
  return T;
}

bool joints_at(const MoveState& st, const kinematics::ArmKinematics& arm, Scalar s,
               const JointArray& seed, JointArray& q_out) noexcept {
  q_out = seed;
  if (st.kind == MoveKind::Joint) {
    for (std::size_t j = 0; j < st.dof; ++j) {
      q_out[j] = s >= 1.0 ? st.q_dest_rad[j]
                          : st.q_start_rad[j] + s * (st.q_dest_rad[j] - st.q_start_rad[j]);
    }
    return true;
  }
  if (st.kind != MoveKind::Linear) return true;
  ArmJoints qa{};
  if (!arm.solve_nearest(line_pose(st, s), arm_part(seed), qa)) return false;
  for (std::size_t j = 0; j < kArmJoints; ++j) q_out[j] = qa[j];
  if (st.table_index >= 0) {
    const auto t = static_cast<std::size_t>(static_cast<unsigned char>(st.table_index));
    q_out[t] = s >= 1.0 ? st.q_dest_rad[t]
                        : st.q_start_rad[t] + s * (st.q_dest_rad[t] - st.q_start_rad[t]);
  }
  return true;
}

PlanStatus plan(const MoveRequest& req, const JointArray& q_now,
                const kinematics::ArmKinematics& arm, const MotionLimits& lim, MoveState& out,
                int* fail_joint) noexcept {
  if (fail_joint) *fail_joint = -1;
  MoveState st = initial_state(req, q_now, lim);
  if (req.kind == MoveKind::None) return PlanStatus::Invalid;
  if (req.kind == MoveKind::Delay) {
    if (!std::isfinite(req.delay_s) || req.delay_s < 0.0) return PlanStatus::Invalid;
    st.delay_s = req.delay_s;
    st.done = req.delay_s <= 0.0;
    out = st;
    return PlanStatus::Ok;
  }
  if (!valid_motion(req, q_now, lim, st.dof)) return PlanStatus::Invalid;

  PathLimits path;
  if (req.kind == MoveKind::Joint) {
    for (std::size_t j = 0; j < st.dof; ++j) {
      st.q_dest_rad[j] = req.q_dest_rad[j];
      path.add(std::fabs(req.q_dest_rad[j] - q_now[j]), lim.qd_max_rad_s[j], lim.qdd_max_rad_s2[j]);
    }
  } else {  // Linear
    if (!set_line(req, q_now, arm, lim, st, path)) return PlanStatus::Invalid;
    const PlanStatus line = check_line(arm, q_now, st, fail_joint);
    if (line != PlanStatus::Ok) return line;
  }

  if (!std::isfinite(path.v)) {  // zero-length move
    st.done = true;
    st.s = 1.0;
    if (req.kind == MoveKind::Joint) st.q_rad = st.q_dest_rad;
    out = st;
    return PlanStatus::Ok;
  }
  st.v_max = path.v * req.speed_pct / 100.0;
  st.accel = path.a * req.accel_pct / 100.0;
  st.decel = path.a * req.decel_pct / 100.0;
  st.stop_decel = std::max(path.a * lim.stop_decel_pct / 100.0, st.decel);
  out = st;
  return PlanStatus::Ok;
}

StepStatus step(MoveState& st, const kinematics::ArmKinematics& arm, Scalar speed_scale,
                Scalar dt_s, int* fail_joint) noexcept {
  if (fail_joint) *fail_joint = -1;
  if (st.done || st.kind == MoveKind::None) {
    st.sd = 0.0;
    return StepStatus::Done;
  }
  ++st.cycles;
  if (!std::isfinite(speed_scale)) speed_scale = 0.0;
  speed_scale = std::clamp(speed_scale, 0.0, 1.0);
  if (st.kind == MoveKind::Delay) return step_delay(st, dt_s);

  const Scalar decel = st.stopping ? st.stop_decel : st.decel;
  const Scalar target = st.stopping ? 0.0 : st.v_max * speed_scale;
  const PathState ps{st.s, st.sd};
  if (st.kind == MoveKind::Joint) return step_joint(st, ps, target, decel, dt_s);
  return step_line(st, arm, ps, target, decel, dt_s, fail_joint);
}

std::size_t predict(MoveState state, SpeedState speed, const kinematics::ArmKinematics& arm,
                    Scalar dt_s, PredictedSample* out, std::size_t n) noexcept {
  if (out == nullptr) return 0;
  for (std::size_t i = 0; i < n; ++i) {
    speed.step(dt_s);
    const StepStatus st = step(state, arm, speed.scale(), dt_s);
    out[i].q_rad = state.q_rad;
    out[i].s = state.s;
    out[i].sd = state.sd;
    out[i].status = st;
    if (st != StepStatus::Moving) return i + 1;
  }
  return n;
}

std::size_t predict_stop(MoveState state, SpeedState speed, const kinematics::ArmKinematics& arm,
                         Scalar dt_s, PredictedSample* out, std::size_t n) noexcept {
  state.stopping = true;
  return predict(state, speed, arm, dt_s, out, n);
}

StopEstimate stopping(const MoveState& state, Scalar dt_s) noexcept {
  if (state.kind != MoveKind::Joint && state.kind != MoveKind::Linear) return {};
  return stop_estimate(state.sd, state.stop_decel, dt_s);
}

}  // namespace vigil::motion
