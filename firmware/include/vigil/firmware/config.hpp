// Controller core parameters, set once at init (parsed from YAML by common/config).
#pragma once

#include <array>
#include <cstdint>

#include "vigil/core/fixed_vector.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/types.hpp"
#include "vigil/kinematics/arm.hpp"

namespace vigil::firmware {

/// The controller's own obstacles: tested against the tool point only.
enum class NativeObstacleKind : std::uint8_t { Box = 0, Cylinder = 1, Sphere = 2, Frustum = 3 };

struct NativeObstacle {
  NativeObstacleKind kind = NativeObstacleKind::Box;
  std::array<Scalar, 3> center_m{};  ///< box centre; cylinder/frustum base centre; sphere centre
  std::array<Scalar, 3> half_extents_m{};  ///< box (axis aligned)
  Scalar radius_m = 0.0;                   ///< sphere, cylinder, frustum base radius
  Scalar radius_top_m = 0.0;               ///< frustum top radius
  Scalar height_m = 0.0;                   ///< cylinder, frustum (along world +z)
};

/// Heartbeat supervision (network-delay fallback). Curve in docs/controller.md.
struct HeartbeatConfig {
  bool enabled = true;
  std::int64_t nominal_period_ns = 32'000'000;  ///< the PC's heartbeat period
  std::int64_t late_ns = 100'000'000;           ///< age where slow-down starts
  std::int64_t lost_ns = 300'000'000;           ///< age where the target speed reaches 0: stop
  Scalar ramp_down_per_s = 4.0;                 ///< max fall rate of the heartbeat scale (1/s)
  Scalar ramp_up_per_s = 1.0;                   ///< max rise rate once heartbeats are back (1/s)
  Scalar curve_exponent =
      1.0;  ///< target = ((lost - age) / (lost - late))^exponent in (late, lost)
  std::uint32_t recover_ok_cycles = 3;  ///< Ok cycles after Lost before motion may resume
  /// Echo age (newest state the PC has seen) thresholds, same curve (docs/firmware.md).
  std::int64_t echo_late_ns = 400'000'000;
  std::int64_t echo_lost_ns = 600'000'000;
};

struct NoiseConfig {
  bool enabled = false;
  std::uint64_t seed = 1;
  Scalar amplitude_rad = 0.0;  ///< vibration amplitude on measured joints
  Scalar frequency_hz = 12.0;  ///< vibration frequency (plus white noise of amplitude/4)
};

struct ControllerConfig {
  std::int64_t cycle_ns = 16'000'000;
  std::size_t dof = 7;            ///< arm joints + table
  kinematics::ArmKinematics arm;  ///< geometry, tool, arm limits and speed limits
  int table_q_index = 6;
  JointArray q_min_rad{}, q_max_rad{};  ///< all joints (arm copied from arm.q_min/q_max)
  JointArray qd_max_rad_s{};            ///< joint speed limits at 100 %
  JointArray qdd_max_rad_s2{};          ///< joint acceleration limits at 100 %
  Scalar linear_speed_max_m_s = 1.0;    ///< straight-line speed at SPEED 100
  Scalar linear_accel_max_m_s2 = 4.0;
  Scalar angular_speed_max_rad_s = 3.0;    ///< tool rotation speed at SPEED 100
  Scalar angular_accel_max_rad_s2 = 12.0;  ///< tool rotation acceleration at ACCEL 100
  Scalar ik_max_joint_step_rad =
      0.2;  ///< straight line / Cartesian jog: larger per-cycle IK change = jump
  Scalar jog_angular_speed_max_rad_s = 0.5;     ///< World/Tool rotation jog at pendant 100 %
  Scalar jog_tool_speed_cap_m_s = 0.25;         ///< ISO 10218-1 reduced speed
  Scalar jog_joint_speed_pct_max = 25.0;        ///< joint jog at pendant 100 %, % of qd_max
  Scalar jog_accel_pct = 50.0;                  ///< jog acceleration, % of the limits
  Scalar monitor_speed_slew_pct_per_s = 100.0;  ///< monitor speed changes at most this fast
  Scalar estop_decel_pct = 100.0;               ///< stop category 1: decelerate at the full limits
  Scalar standstill_rad_s = 1e-4;
  JointArray initial_q_rad{};
  HeartbeatConfig heartbeat;
  NoiseConfig noise;
  FixedVector<NativeObstacle, kMaxNativeObstacles> native_obstacles;
};

}  // namespace vigil::firmware
