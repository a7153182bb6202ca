// Move -> motion request (move_planning.hpp): the firmware's planning, shared with the watchdog.
#include "vigil/motion/move_planning.hpp"

namespace vigil::motion {

Iso3 target_pose(const protocol::Move& m) noexcept {
  Iso3 T = Iso3::Identity();
  T.linear() = Quat(m.quat_target_wxyz[0], m.quat_target_wxyz[1], m.quat_target_wxyz[2],
                    m.quat_target_wxyz[3])
                   .normalized()
                   .toRotationMatrix();
  T.translation() = Vec3(m.p_target_m[0], m.p_target_m[1], m.p_target_m[2]);
  return T;
}

bool resolve_target(const protocol::Move& m, const JointArray& q_from,
                    const kinematics::ArmKinematics& arm, const MotionLimits& lim,
                    JointArray& q_dest, kinematics::IkStatus* ik) noexcept {
  JointArray q = q_from;
  const int t = lim.table_index;
  if (t >= 0 && static_cast<std::size_t>(t) < kMaxJoints)
    q[static_cast<std::size_t>(t)] = m.table_target_rad;
  ArmJoints qa{};
  if (!arm.solve_nearest(target_pose(m), arm_part(q_from), qa, ik)) return false;
  for (std::size_t j = 0; j < kArmJoints; ++j) q[j] = qa[j];
  for (std::size_t j = 0; j < kMaxJoints; ++j) q_dest[j] = j < lim.dof ? q[j] : 0.0;
  return true;
}

MoveRequest move_request(const protocol::Move& m, const kinematics::ArmKinematics& arm) noexcept {
  MoveRequest req;
  req.kind = m.type;
  req.speed_pct = m.speed_pct;
  req.accel_pct = m.accel_pct;
  req.decel_pct = m.decel_pct;
  req.delay_s = m.delay_s;
  req.q_dest_rad = m.q_target_rad;
  req.T_world_tool_dest =
      m.cartesian_target ? target_pose(m) : arm.tool_pose(arm_part(m.q_target_rad));
  return req;
}

}  // namespace vigil::motion
