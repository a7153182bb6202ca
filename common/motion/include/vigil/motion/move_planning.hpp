// How a move becomes a motion request: the Cartesian target resolved to joints, the request
// built from the move. One copy, called by the firmware when a move starts and by the
// watchdog when it predicts the move the firmware will start. Pure, noexcept, heap-free.
#pragma once

#include "vigil/core/types.hpp"
#include "vigil/kinematics/arm.hpp"
#include "vigil/motion/move.hpp"
#include "vigil/protocol/move.hpp"

namespace vigil::motion {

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
