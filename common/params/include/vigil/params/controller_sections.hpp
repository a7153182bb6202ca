// The controller's sections of params.yaml, read once for every executable (docs/params.md).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vigil/cell/cell_model.hpp"
#include "vigil/config/reader.hpp"
#include "vigil/core/types.hpp"

namespace vigil::params {

/// What the cell contributes: dof, speed limits (upper bounds of the file's), joint limits
/// (continuous joints: +-4 pi), home pose.
struct CellLimits {
  std::size_t dof = 7;
  JointArray qd_limit_rad_s{};  ///< URDF velocity limits (90 deg/s where the URDF has none)
  JointArray q_min_rad{}, q_max_rad{};
  JointArray home_rad{};
};
[[nodiscard]] CellLimits cell_limits(const cell::CellModel& cell);

enum class ObstacleKind : std::uint8_t { Box = 0, Cylinder = 1, Sphere = 2, Frustum = 3 };

/// One `native_obstacles:` entry, SI units.
struct NativeObstacleSpec {
  std::string name;
  ObstacleKind kind = ObstacleKind::Box;
  std::array<double, 3> center_m{};
  std::array<double, 3> half_extents_m{};
  double radius_m = 0.0;
  double radius_top_m = 0.0;
  double height_m = 0.0;
};

/// `controller:`, `heartbeat:`, `noise:`, `native_obstacles:` and `link:`, SI units.
struct ControllerSections {
  // controller:
  std::int64_t cycle_ns = 16'000'000;
  JointArray qd_max_rad_s{}, qdd_max_rad_s2{};
  double linear_speed_max_m_s = 1.0, linear_accel_max_m_s2 = 4.0;
  double angular_speed_max_rad_s = 0.0, angular_accel_max_rad_s2 = 0.0;
  double ik_max_joint_step_rad = 0.0;
  double jog_tool_speed_cap_m_s = 0.25, jog_angular_speed_max_rad_s = 0.0;
  double jog_joint_speed_pct = 25.0, jog_accel_pct = 50.0;
  double monitor_speed_slew_pct_per_s = 100.0, estop_decel_pct = 100.0;
  double standstill_rad_s = 0.0;
  double servo_bandwidth_hz = 0.0;
  JointArray initial_q_rad{};
  // heartbeat:
  bool heartbeat_enabled = true;
  std::int64_t heartbeat_period_ns = 32'000'000, heartbeat_late_ns = 100'000'000,
               heartbeat_lost_ns = 300'000'000;
  double heartbeat_ramp_down_per_s = 4.0, heartbeat_ramp_up_per_s = 1.0,
         heartbeat_curve_exponent = 1.0;
  std::uint32_t heartbeat_recover_ok_cycles = 3;
  std::int64_t heartbeat_echo_late_ns = 400'000'000, heartbeat_echo_lost_ns = 600'000'000;
  // noise:
  bool noise_enabled = false;
  std::uint64_t noise_seed = 1;
  double noise_amplitude_rad = 0.0, noise_frequency_hz = 12.0;
  // native_obstacles:
  std::vector<NativeObstacleSpec> native_obstacles;
  // link:
  std::uint32_t publish_every_cycles = 2;
};

/// Reads the five sections of `root` strictly: every key typed and ranged as documented in
/// docs/params.md, the ranges those of the consumers (the firmware, the DDS link). Errors stay
/// in the reader (file:line:column and key path); the caller ends with root.finish().
[[nodiscard]] ControllerSections read_controller_sections(config::Reader& root,
                                                          const CellLimits& cell);

}  // namespace vigil::params
