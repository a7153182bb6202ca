// The `planner:` section of a cell's params.yaml (strict reader): scan, map, table, weights,
// constraint parameters and per-pair collision thresholds.
#pragma once

#include <string>
#include <vector>

#include "vigil/cell/cell_model.hpp"
#include "vigil/config/reader.hpp"
#include "vigil/planner/constraints.hpp"
#include "vigil/planner/scan_planner.hpp"

namespace vigil::planner {

/// Collision thresholds of all pairs between two links (eq. 5), m.
struct PairThreshold {
  std::string link_a, link_b;
  Scalar d_low_m = 0.010;
  Scalar d_high_m = 0.050;
};

struct PlannerConfig {
  PlanSettings settings;
  std::string part_link = "part";
  /// Table limits for planning; <= 0: the controller's (params.yaml controller:), capped by
  /// the URDF velocity limit.
  Scalar table_speed_max_rad_s = 0.0;
  Scalar table_accel_max_rad_s2 = 0.0;
  ArmJoints joint_gamma{1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  SingularityParams singularity;
  Scalar collision_gamma = 1.0;
  PairCombine pair_combine = PairCombine::Product;
  Scalar d_low_m = 0.010;  ///< every pair not listed in `pairs`
  Scalar d_high_m = 0.050;
  std::vector<PairThreshold> pairs;
  /// The controller's joint limits at 100 % as the controller reads them (controller: keys or
  /// their defaults from the cell; deg/s, deg/s^2, J1..J6 then the table); the program's
  /// SPEED/ACCEL are computed from them. Filled by load_planner_config.
  std::vector<double> controller_speed_deg_s;
  std::vector<double> controller_accel_deg_s2;
};

/// Ranges of the `planner:` keys, shared by the file reader and vigil-plan's options (which
/// set the same values), so that neither bypasses the other's bounds.
namespace ranges {
inline constexpr config::Range kPartSizeM{1e-3, 2.0, "m"};
inline constexpr config::Range kGridSizeM{0.0, 2.0, "m"};
inline constexpr config::Range kPasses{1, 100};
inline constexpr config::Range kStandoffM{0.0, 1.0, "m"};
inline constexpr config::Range kRingZM{-1.0, 2.0, "m"};
inline constexpr config::Range kElevationDeg{-90.0, 90.0, "deg"};
inline constexpr config::Range kToolRollDeg{-360.0, 360.0, "deg"};
inline constexpr config::Range kSpeedMS{1e-4, 2.0, "m/s"};
inline constexpr config::Range kDtS{0.016, 10.0, "s"};
inline constexpr config::Range kThetaRows{8, 7200};
inline constexpr config::Range kSubsteps{1, 64};
inline constexpr config::Range kTableSpeedDegS{0.0, 3600.0, "deg/s"};
inline constexpr config::Range kTableAccelDegS2{0.0, 36000.0, "deg/s^2"};
inline constexpr config::Range kWeight{0.0, 1e9};
inline constexpr config::Range kHorizonSteps{1, 1000};
inline constexpr config::Range kStartStride{1, 7200};
inline constexpr config::Range kGamma{0.0, 100.0};
}  // namespace ranges

/// Reads the keys of `planner` into cfg (absent keys keep cfg's values). Errors stay in the
/// reader (file:line:column); call finish() on the top-level reader afterwards.
void read_planner_section(config::Reader& planner, PlannerConfig& cfg);

/// Loads `file` (the whole parameter file): reads `planner`, and the controller's sections
/// (controller, heartbeat, noise, native_obstacles, link) through the shared reader
/// (vigil::params) against `cell`, so that a file is refused here exactly as by the
/// controller and the watchdog; skips the other known sections, fails on anything else.
[[nodiscard]] Status<config::ConfigErrorInfo> load_planner_config(const std::filesystem::path& file,
                                                                  const cell::CellModel& cell,
                                                                  PlannerConfig& cfg);
/// The same from text; `origin` names it in messages.
[[nodiscard]] Status<config::ConfigErrorInfo> load_planner_config_text(const std::string& text,
                                                                       const std::string& origin,
                                                                       const cell::CellModel& cell,
                                                                       PlannerConfig& cfg);

/// Builds the constraint set of eq. 3: joint limits (eq. 4), singularity, and collision
/// (eq. 5) when `distances` is not null.
[[nodiscard]] ConstraintSet make_constraints(const PlannerConfig& cfg,
                                             const kinematics::ArmKinematics& arm,
                                             DistanceProvider* distances);

}  // namespace vigil::planner
