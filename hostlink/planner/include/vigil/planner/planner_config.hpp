// The `planner:` section of a cell's params.yaml (strict reader): scan, map, table, weights,
// constraint parameters and per-pair collision thresholds.
#pragma once

#include <string>
#include <vector>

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
  Scalar d_low_m = 0.010;   ///< every pair not listed in `pairs`
  Scalar d_high_m = 0.050;
  std::vector<PairThreshold> pairs;
  /// From the controller: section when the file has one (deg/s, deg/s^2, J1..J6 then the
  /// table); the program's SPEED/ACCEL are computed from them. Empty when absent.
  std::vector<double> controller_speed_deg_s;
  std::vector<double> controller_accel_deg_s2;
};

/// Reads the keys of `planner` into cfg (absent keys keep cfg's values). Errors stay in the
/// reader (file:line:column); call finish() on the top-level reader afterwards.
void read_planner_section(config::Reader& planner, PlannerConfig& cfg);

/// Loads `file` (the whole parameter file): reads `planner` and the joint speed/acceleration
/// limits of `controller`, skips the other known sections, fails on anything else.
[[nodiscard]] Status<config::ConfigErrorInfo> load_planner_config(
    const std::filesystem::path& file, PlannerConfig& cfg);

/// Builds the constraint set of eq. 3: joint limits (eq. 4), singularity, and collision
/// (eq. 5) when `distances` is not null.
[[nodiscard]] ConstraintSet make_constraints(const PlannerConfig& cfg,
                                             const kinematics::ArmKinematics& arm,
                                             DistanceProvider* distances);

}  // namespace vigil::planner
