// Scan planning on a cell: maps over (theta_R, t) from IK and the constraints, Ray Shooting
// and DP on them, the arm's joint path along the chosen table path, and its verification.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vigil/cell/cell_model.hpp"
#include "vigil/core/result.hpp"
#include "vigil/core/types.hpp"
#include "vigil/planner/config_map.hpp"
#include "vigil/planner/constraints.hpp"
#include "vigil/planner/scan_pattern.hpp"
#include "vigil/planner/table_planner.hpp"

namespace vigil::planner {

/// Progress callback for long runs: (stage, done, total).
using Progress = std::function<void(const char* stage, std::size_t done, std::size_t total)>;

/// The parts of a cell the planner needs: the arm with its tool, the tree (for the table and
/// the part), the table joint and the part's link.
class CellGeometry {
 public:
  /// Errors when the cell has no table joint or no link named `part_link`.
  [[nodiscard]] static Result<CellGeometry, PlanErrorInfo> from_cell(const cell::CellModel& cell,
                                                                     const std::string& part_link);

  [[nodiscard]] const kinematics::ArmKinematics& arm() const noexcept { return arm_; }
  [[nodiscard]] int table_q_index() const noexcept { return table_q_; }
  [[nodiscard]] const JointArray& home() const noexcept { return home_; }
  /// Part frame in world at table angle theta (rad).
  [[nodiscard]] Iso3 T_world_part(Scalar theta_rad) const noexcept;
  /// Table joint limits and speed limit from the URDF.
  [[nodiscard]] Scalar table_min_rad() const noexcept { return table_min_; }
  [[nodiscard]] Scalar table_max_rad() const noexcept { return table_max_; }
  [[nodiscard]] Scalar table_speed_max_rad_s() const noexcept { return table_speed_; }
  /// Joint values of the whole mechanism from arm joints and a table angle (others at home).
  [[nodiscard]] JointArray joints(const ArmJoints& arm_q, Scalar theta_rad) const noexcept;

 private:
  kinematics::ArmKinematics arm_;
  kinematics::Tree tree_;
  int table_q_ = -1;
  int part_link_ = -1;
  JointArray home_{};
  Scalar table_min_ = 0.0, table_max_ = 0.0, table_speed_ = 0.0;
};

/// One map per IK branch (arm_posture().branch) and their cell-wise maximum (Fig. 7).
struct BranchMaps {
  std::vector<ConfigMap> branch;  ///< kArmBranches maps
  ConfigMap best;
  std::size_t ik_calls = 0;
  std::size_t evaluations = 0;       ///< constraint-set evaluations
  std::size_t full_evaluations = 0;  ///< evaluations that reached the expensive constraints
};

/// For every row theta_r and step t: IK of the scan pose, every solution scored by the
/// constraints; each branch keeps its best (max f). Rows are one revolution.
[[nodiscard]] BranchMaps build_maps(const CellGeometry& cell, const ScanPath& scan,
                                    std::size_t rows, ConstraintSet& constraints,
                                    const Progress& progress = {});

/// The arm's joints along a table path (theta per step), staying on one IK branch and
/// unwrapping J4/J6 (2 pi copies within limits) towards the previous step.
struct JointPath {
  std::vector<JointArray> q;  ///< per step, whole mechanism
  std::vector<Scalar> f;      ///< exact f (eq. 3) per step
  Scalar min_f = 0.0;
  std::size_t min_f_step = 0;
};
[[nodiscard]] Result<JointPath, PlanErrorInfo> joint_path(const CellGeometry& cell,
                                                          const ScanPath& scan,
                                                          const std::vector<Scalar>& theta_rad,
                                                          int branch, ConstraintSet& constraints);

/// Clearance along a joint path, linearly interpolated in joint space (what a joint move
/// executes), `subsamples` points per step. Uses a DistanceProvider (per pair).
struct PathClearance {
  Scalar min_distance_m = 0.0;
  std::size_t min_step = 0;
  std::string min_pair;
  std::size_t samples = 0;
  std::size_t below_d_low = 0;  ///< samples where some pair is under its d_low
  bool query_failed = false;
};
[[nodiscard]] PathClearance check_clearance(DistanceProvider& distances,
                                            const std::vector<JointArray>& q,
                                            std::size_t subsamples);

/// A collision-checked joint-move chain between a rest pose and a scan end point.
struct Transit {
  std::vector<JointArray> q;  ///< poses after `from` (the last one is `to`)
  PathClearance clearance;    ///< of from -> q[0] -> ... -> q.back()
};
/// Approach from `from` to the scan pose `to` (tool pose T_world_tool_to, arm on `branch`):
/// first the table turns to the target angle with the arm at rest, then the arm moves, direct
/// or through a via point lifted up and backed off along the view axis. Takes the first
/// candidate whose whole chain keeps `margin_m` of clearance; NoPath when none does. For a
/// retreat, plan the approach from the rest pose and run it backwards.
[[nodiscard]] Result<Transit, PlanErrorInfo> plan_transit(
    const CellGeometry& cell, DistanceProvider& distances, const JointArray& from,
    const JointArray& to, const Iso3& T_world_tool_to, int branch, Scalar margin_m);

/// Everything a plan run needs besides the cell.
struct PlanSettings {
  ScanParams scan;
  std::size_t theta_rows = 180;
  int substeps = 4;
  TableLimits table;
  CostWeights weights;
  RayShootingOptions ray;
  DpOptions dp;
  bool run_dp = true;
  int branch = -1;  ///< -1: plan every branch and keep the cheapest
};

/// Result of planning one branch.
struct BranchPlan {
  int branch = -1;
  bool feasible = false;
  std::string failure;  ///< why not, when !feasible
  TablePath ray;        ///< ray shooting
  std::optional<TablePath> dp;
  double ray_ms = 0.0;
  double dp_ms = 0.0;
  float ray_min_map_f = 0.0F;
};

struct ScanPlan {
  ScanPath scan;
  BranchMaps maps;
  std::vector<BranchPlan> branches;  ///< every branch tried
  int chosen = -1;                   ///< index into branches; -1: no plan (see failure)
  std::string failure;               ///< why no branch gave a plan
  JointPath joints;
  std::vector<Scalar> theta_rad;     ///< chosen table path (ray shooting)
  std::vector<Scalar> dp_theta_rad;  ///< DP path on the chosen branch (for the pictures)
  double map_ms = 0.0;
  double ray_ms_total = 0.0;
  double dp_ms_total = 0.0;
  Scalar delta_rad = 0.0;
  int v_max = 0, n_max = 0;
};

/// Scan -> maps -> per-branch Ray Shooting (+ DP) -> cheapest branch -> joint path.
/// Errors on bad settings; when no branch has a path the plan comes back with chosen = -1
/// (maps kept, for the pictures).
[[nodiscard]] Result<ScanPlan, PlanErrorInfo> plan_scan(const CellGeometry& cell,
                                                        const PlanSettings& settings,
                                                        ConstraintSet& constraints,
                                                        const Progress& progress = {});

}  // namespace vigil::planner
