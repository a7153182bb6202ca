// A move as the program or the PC gives it: the one definition the firmware, the wire and the
// watchdog share. Trivially copyable, fixed size.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#include "vigil/core/types.hpp"
#include "vigil/protocol/vocabulary.hpp"

namespace vigil::protocol {

/// One AUTO instruction. Cartesian targets are world tool poses, resolved to joints (IK nearest
/// to the joints of the moment) when the move starts (motion::resolve_target).
struct Move {
  MoveType type = MoveType::None;
  bool cartesian_target = false;       ///< destination given as a tool pose (IK at start of move)
  JointArray q_target_rad{};           ///< joint target (all joints, table included)
  std::array<Scalar, 3> p_target_m{};  ///< tool position target, world
  std::array<Scalar, 4> quat_target_wxyz{1, 0, 0, 0};  ///< tool orientation target, world
  Scalar table_target_rad = 0.0;                       ///< table joint target for Cartesian targets
  Scalar speed_pct = 100.0;                            ///< program SPEED, 0..100 % of the limits
  Scalar accel_pct = 100.0;                            ///< program ACCEL, 0..100 %
  Scalar decel_pct = 100.0;                            ///< program DECEL, 0..100 %
  Scalar delay_s = 0.0;                                ///< for MoveType::Delay
  std::uint32_t id = 0;  ///< instruction id (program line or PC sequence)

  friend bool operator==(const Move&, const Move&) = default;
};
static_assert(std::is_trivially_copyable_v<Move>);

}  // namespace vigil::protocol
