// AUTO move execution as a pure, copyable state machine: joint-interpolated (eq. 1) and
// straight-line (eq. 2) moves on the online profile. The firmware runs it every cycle; the
// watchdog copies the published MoveState/SpeedState and runs the same step() forward.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "vigil/core/limits.hpp"
#include "vigil/core/types.hpp"
#include "vigil/kinematics/arm.hpp"
#include "vigil/motion/profile.hpp"
#include "vigil/protocol/vocabulary.hpp"

namespace vigil::motion {

/// The kind of a move: the protocol's move type (vigil/protocol/vocabulary.hpp).
using MoveKind = protocol::MoveType;

/// Limits of the mechanism at 100 %, shared by all moves (from ControllerConfig).
struct MotionLimits {
  std::size_t dof = 7;
  int table_index = 6;  ///< q index of the non-arm joint interpolated linearly (-1: none)
  JointArray qd_max_rad_s{};
  JointArray qdd_max_rad_s2{};
  Scalar linear_speed_max_m_s = 1.0;
  Scalar linear_accel_max_m_s2 = 4.0;
  Scalar angular_speed_max_rad_s = 3.0;
  Scalar angular_accel_max_rad_s2 = 12.0;
  Scalar stop_decel_pct = 100.0;    ///< controlled stops, % of the accel limits
  Scalar max_joint_step_rad = 0.2;  ///< straight line: larger per-cycle IK change = jump
};

/// What a move is asked to do (the firmware resolves Cartesian targets to q_dest first).
struct MoveRequest {
  MoveKind kind = MoveKind::None;
  JointArray q_dest_rad{};  ///< Joint: destination; Linear: table (and arm seed) at the end
  Iso3 T_world_tool_dest = Iso3::Identity();  ///< Linear: destination tool pose
  Scalar speed_pct = 100.0;                   ///< program SPEED
  Scalar accel_pct = 100.0;                   ///< program ACCEL
  Scalar decel_pct = 100.0;                   ///< program DECEL
  Scalar delay_s = 0.0;                       ///< Delay
};

/// Monitor speed slew and heartbeat scale: everything that sets the speed target.
/// step() is what the firmware does every cycle after it has set the two targets.
struct SpeedState {
  Scalar monitor_cmd_pct = 100.0;  ///< last accepted request (target of the slew)
  Scalar monitor_pct = 100.0;      ///< slewed monitor speed
  Scalar slew_pct_per_s = 100.0;
  Scalar hb_target = 1.0;  ///< heartbeat curve value for the current age
  Scalar hb_scale = 1.0;   ///< ramped heartbeat scale, 0..1
  Scalar hb_ramp_up_per_s = 1.0;
  Scalar hb_ramp_down_per_s = 4.0;

  void step(Scalar dt_s) noexcept;
  /// Effective speed factor 0..1 = monitor_pct / 100 * hb_scale.
  [[nodiscard]] Scalar scale() const noexcept;
};

/// Everything an exact step needs; trivially copyable (published in CurrentMotion).
struct MoveState {
  MoveKind kind = MoveKind::None;
  bool stopping = false;  ///< controlled stop: target speed 0 at stop_decel
  bool done = false;      ///< destination reached (sd = 0)
  std::uint8_t dof = 0;
  std::int8_t table_index = -1;
  JointArray q_start_rad{};
  JointArray q_dest_rad{};
  JointArray q_rad{};                 ///< joints at s (the last command; IK seed of Linear)
  JointArray qd_max_rad_s{};          ///< Linear: joint speed limits for path-speed scaling
  std::array<Scalar, 3> p_start_m{};  ///< Linear: start tool position, world
  std::array<Scalar, 3> p_delta_m{};  ///< Linear: destination - start
  std::array<Scalar, 4> quat_start_wxyz{1, 0, 0, 0};
  std::array<Scalar, 3> axis{1, 0, 0};  ///< Linear: constant rotation axis, world
  Scalar angle_rad = 0.0;               ///< Linear: total rotation about axis
  Scalar v_max = 0.0;                   ///< path speed at monitor 100 %, 1/s (SPEED applied)
  Scalar accel = 0.0;                   ///< path accel, 1/s^2 (ACCEL applied)
  Scalar decel = 0.0;                   ///< path decel, 1/s^2 (DECEL applied)
  Scalar stop_decel = 0.0;              ///< path decel of controlled stops, 1/s^2
  Scalar max_joint_step_rad = 0.2;
  Scalar delay_s = 0.0;
  Scalar s = 0.0;            ///< path parameter 0..1
  Scalar sd = 0.0;           ///< ds/dt, 1/s
  std::uint32_t cycles = 0;  ///< cycles stepped since the move started
};
static_assert(std::is_trivially_copyable_v<MoveState>);
static_assert(std::is_trivially_copyable_v<SpeedState>);

enum class PlanStatus : std::uint8_t {
  Ok = 0,
  Invalid,      ///< kind None, non-finite values, percentages outside (0, 100]
  Unreachable,  ///< Linear: a point of the line has no IK solution
  JointLimit,   ///< Linear: the line leaves the joint limits
};
const char* to_string(PlanStatus s) noexcept;

enum class StepStatus : std::uint8_t {
  Moving = 0,   ///< still on the way (or held at standstill while stopping)
  Done,         ///< destination reached, sd = 0
  Unreachable,  ///< Linear: IK failed or jumped by more than max_joint_step_rad
  JointLimit,   ///< Linear: the next point needs a joint beyond its limits
};
const char* to_string(StepStatus s) noexcept;

/// A straight line whose joint speed limits force the path below this fraction of its
/// programmed speed is too close to a singularity: the move stops with Unreachable.
inline constexpr Scalar kSingularSpeedFraction = 1e-3;

/// Samples of the straight line that plan() checks for IK before the move starts.
inline constexpr int kLinePlanSamples = 32;

/// Builds the state of a move starting at q_now (joints of the current command).
/// Linear moves are checked at kLinePlanSamples points (IK chained from q_now).
/// On failure `fail_joint` names the joint (or -1). Bounded work, no heap.
[[nodiscard]] PlanStatus plan(const MoveRequest& req, const JointArray& q_now,
                              const kinematics::ArmKinematics& arm, const MotionLimits& lim,
                              MoveState& out, int* fail_joint = nullptr) noexcept;

/// One cycle: advances the profile with target v_max * speed_scale (0 when stopping) and
/// writes the joints at the new s into state.q_rad. After a failure the state is unchanged
/// except sd = 0 (the firmware holds the last command). `fail_joint` as in plan().
[[nodiscard]] StepStatus step(MoveState& state, const kinematics::ArmKinematics& arm,
                              Scalar speed_scale, Scalar dt_s, int* fail_joint = nullptr) noexcept;

/// Joints of a move at path parameter s (Joint: eq. 1; Linear: eq. 2 + IK nearest to seed).
/// False when IK fails (Linear).
[[nodiscard]] bool joints_at(const MoveState& state, const kinematics::ArmKinematics& arm, Scalar s,
                             const JointArray& seed, JointArray& q_out) noexcept;

/// Tool pose of a Linear move at s (eq. 2).
[[nodiscard]] Iso3 line_pose(const MoveState& state, Scalar s) noexcept;

/// One predicted cycle.
struct PredictedSample {
  JointArray q_rad{};
  Scalar s = 0.0;
  Scalar sd = 0.0;
  StepStatus status = StepStatus::Moving;
};

/// Runs the same cycle the firmware runs (speed.step, then step) n times from copies of the
/// published state; writes up to n samples and returns how many were written (stops after
/// Done or a failure, which is the last sample). No new requests, heartbeat target frozen.
std::size_t predict(MoveState state, SpeedState speed, const kinematics::ArmKinematics& arm,
                    Scalar dt_s, PredictedSample* out, std::size_t n) noexcept;

/// As predict(), but with a controlled stop requested now (state.stopping = true):
/// the path the robot takes if it is stopped this cycle.
std::size_t predict_stop(MoveState state, SpeedState speed, const kinematics::ArmKinematics& arm,
                         Scalar dt_s, PredictedSample* out, std::size_t n) noexcept;

/// Path distance and time to stop from the state's current speed at its stop decel.
[[nodiscard]] StopEstimate stopping(const MoveState& state, Scalar dt_s) noexcept;

/// Copies the arm part of a JointArray.
[[nodiscard]] inline ArmJoints arm_part(const JointArray& q) noexcept {
  ArmJoints a{};
  for (std::size_t i = 0; i < kArmJoints; ++i) a[i] = q[i];
  return a;
}

}  // namespace vigil::motion
