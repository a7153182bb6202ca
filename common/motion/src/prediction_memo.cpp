// Bitwise state comparison for PredictionMemo.
#include "vigil/motion/prediction_memo.hpp"

#include <cstring>

namespace vigil::motion {

namespace {

template <typename T>
bool bits(const T& a, const T& b) noexcept {
  static_assert(std::is_trivially_copyable_v<T>);
  // The memo's contract is bit equality (step() is pure: the same bits in give the same bits
  // out); padding or -0.0 vs 0.0 can only make a match fail, and a miss recomputes.
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison)
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

}  // namespace

bool same_state(const MoveState& a, const MoveState& b) noexcept {
  // Every field but `cycles`, a counter step() only increments (no later state or sample
  // depends on it; the watchdog's reconstructed state has 0). A new field must be added here:
  // the size check fails otherwise.
  static_assert(sizeof(MoveState) == 8 + 4 * sizeof(JointArray) + 22 * sizeof(Scalar) + 8,
                "MoveState changed: compare the new field in same_state");
  return a.kind == b.kind && a.stopping == b.stopping && a.done == b.done && a.dof == b.dof &&
         a.table_index == b.table_index && bits(a.q_start_rad, b.q_start_rad) &&
         bits(a.q_dest_rad, b.q_dest_rad) && bits(a.q_rad, b.q_rad) &&
         bits(a.qd_max_rad_s, b.qd_max_rad_s) && bits(a.p_start_m, b.p_start_m) &&
         bits(a.p_delta_m, b.p_delta_m) && bits(a.quat_start_wxyz, b.quat_start_wxyz) &&
         bits(a.axis, b.axis) && bits(a.angle_rad, b.angle_rad) && bits(a.v_max, b.v_max) &&
         bits(a.accel, b.accel) && bits(a.decel, b.decel) && bits(a.stop_decel, b.stop_decel) &&
         bits(a.max_joint_step_rad, b.max_joint_step_rad) && bits(a.delay_s, b.delay_s) &&
         bits(a.s, b.s) && bits(a.sd, b.sd);
}

bool same_speed(const SpeedState& a, const SpeedState& b) noexcept {
  static_assert(sizeof(SpeedState) == 7 * sizeof(Scalar), "SpeedState has padding or new fields");
  return bits(a, b);
}

}  // namespace vigil::motion
