// How a move becomes a motion request: the Cartesian target resolved to joints, the request
// built from the move. One copy, called by the firmware when a move starts and by the
// watchdog when it predicts the move the firmware will start. Pure, noexcept, heap-free.
#pragma once

#include <cstddef>

#include "vigil/core/types.hpp"
#include "vigil/kinematics/arm.hpp"
#include "vigil/motion/move.hpp"
#include "vigil/protocol/move.hpp"

namespace vigil::motion {

/// The motion limits of the controller's configuration, the one mapping for both ends: the
/// firmware maps its firmware::ControllerConfig, the watchdog the params file's
/// params::ControllerSections (both name these fields alike). dof: joints including the table;
/// table_index: the table's q index (-1: none).
template <typename ControllerSettings>
[[nodiscard]] MotionLimits limits_of(const ControllerSettings& c, std::size_t dof,
                                     int table_index) noexcept {
  MotionLimits l;
  l.dof = dof;
  l.table_index = table_index;
  l.qd_max_rad_s = c.qd_max_rad_s;
  l.qdd_max_rad_s2 = c.qdd_max_rad_s2;
  l.linear_speed_max_m_s = c.linear_speed_max_m_s;
  l.linear_accel_max_m_s2 = c.linear_accel_max_m_s2;
  l.angular_speed_max_rad_s = c.angular_speed_max_rad_s;
  l.angular_accel_max_rad_s2 = c.angular_accel_max_rad_s2;
  l.stop_decel_pct = c.estop_decel_pct;
  l.max_joint_step_rad = c.ik_max_joint_step_rad;
  return l;
}

/// The world tool pose of a Cartesian target (position; quaternion w x y z, normalised).
[[nodiscard]] Iso3 target_pose(const protocol::Move& m) noexcept;

/// The joint destination of a Cartesian move started at q_from: the arm joints by IK nearest
/// to q_from's, the table joint (lim.table_index, if any) at m.table_target_rad, the other
/// joints below lim.dof as in q_from and those at and above it 0. False when the IK finds no
/// solution; `ik` (if given) then says why (OutOfLimits: outside the joint limits).
/// Table limits are the caller's check (the firmware refuses the move before this).
[[nodiscard]] bool resolve_target(const protocol::Move& m, const JointArray& q_from,
                                  const kinematics::ArmKinematics& arm, const MotionLimits& lim,
                                  JointArray& q_dest, kinematics::IkStatus* ik = nullptr) noexcept;

/// The request of a move whose joint destination is m.q_target_rad (resolved first for a
/// Cartesian move): Linear moves aim at target_pose(m) for Cartesian targets, else at the
/// tool pose of the joint target.
[[nodiscard]] MoveRequest move_request(const protocol::Move& m,
                                       const kinematics::ArmKinematics& arm) noexcept;

}  // namespace vigil::motion
