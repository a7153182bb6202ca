// The steps of a vigil-plan run around plan_scan: the scene and table limits it plans with,
// approach and retreat from home, their joint sub-steps, the program's options (ACCEL) and
// the JSON summary (docs/tools/vigil-plan.md).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vigil/cell/cell_model.hpp"
#include "vigil/core/result.hpp"
#include "vigil/geometry/scene.hpp"
#include "vigil/planner/planner_config.hpp"
#include "vigil/planner/program_writer.hpp"
#include "vigil/planner/scan_planner.hpp"

namespace vigil::planner {

/// The cell's scene with the watchdog's thresholds of `cfg` (d_low/d_high, per link pair).
/// InvalidArgument naming the pair (or "scene: ...") when the cell or a pair is refused.
[[nodiscard]] Result<geometry::Scene, PlanErrorInfo> make_plan_scene(const cell::CellModel& cell,
                                                                     const PlannerConfig& cfg);

/// Table limits to plan with: the table's range from the URDF, the planner's own speed and
/// acceleration when set, else the controller's, the speed never above the URDF's.
/// InvalidArgument when no speed or acceleration limit is known; `params_origin` names the
/// parameter file in that message.
[[nodiscard]] Result<TableLimits, PlanErrorInfo> plan_table_limits(
    const PlannerConfig& cfg, const CellGeometry& geo, const std::string& params_origin);

/// The joint-move chain start -> chain[0] -> ... split into steps where no joint moves more
/// than max_step_rad (the same joint-space lines), so that a swept pre-motion check proves
/// each one within its bisection budget. Ends at chain.back(); start itself is not repeated.
[[nodiscard]] std::vector<JointArray> subdivide_joint_moves(const JointArray& start,
                                                            const std::vector<JointArray>& chain,
                                                            Scalar max_step_rad);

/// Approach from home and retreat to home around a planned scan.
struct Transits {
  std::vector<JointArray> approach;  ///< home -> ... -> scan start, sub-stepped
  std::vector<JointArray> retreat;   ///< scan end -> ... -> home at the end angle, sub-stepped
  PathClearance approach_clearance;  ///< samples == 0 (min -1 m) when the approach failed
  PathClearance retreat_clearance;
  std::optional<std::string> approach_error;  ///< why no approach was found
  std::optional<std::string> retreat_error;
  [[nodiscard]] bool ok() const noexcept { return !approach_error && !retreat_error; }
};

/// What plan_transits needs: the planned scan (plan.chosen >= 0) and the transit limits.
struct TransitRequest {
  Scalar margin_m = 0.005;              ///< clearance every transit chain keeps
  Scalar max_step_rad = deg2rad(10.0);  ///< sub-step size (subdivide_joint_moves)
};

/// Approach from home (table at 0): the table turns first, then the arm moves in (through a
/// lifted via point when the direct move would pass too close); the retreat is the approach
/// planned from home at the end angle, run backwards. The table stays at its end angle.
[[nodiscard]] Transits plan_transits(const CellGeometry& geo, DistanceProvider& distances,
                                     const ScanPlan& plan, const TransitRequest& request = {});

/// A plan is collision free when both transits exist and the scan keeps a clearance > 0.
[[nodiscard]] bool collision_free(const Transits& transits, const PathClearance& scan_clearance);
/// What made a plan not collision free ("no approach from home (...)", "the scan path
/// touches an obstacle (...)", joined by "; "); empty when it is collision free.
[[nodiscard]] std::string collision_failure(const Transits& transits,
                                            const PathClearance& scan_clearance);

/// The program's limits and header comments: speeds from the URDF and the controller's
/// limits at 100 % (params.yaml controller:); ACCEL `accel_pct` when given, else the
/// table's planned acceleration as a share of the controller's (1..100 %).
struct ProgramRequest {
  const PlannerConfig* cfg = nullptr;  ///< settings.table holds the planned limits
  const CellGeometry* geo = nullptr;
  const ScanPlan* plan = nullptr;  ///< plan->chosen >= 0
  const PathClearance* scan_clearance = nullptr;
  std::optional<double> accel_pct;
};
[[nodiscard]] ProgramOptions plan_program_options(const ProgramRequest& request);

/// Speed and acceleration of a table path (delta units per step of dt_s), deg.
struct TableMotion {
  double theta_start_deg = 0.0;
  double theta_end_deg = 0.0;
  double speed_max_deg_s = 0.0;
  double accel_max_deg_s2 = 0.0;
  double accel_rms_deg_s2 = 0.0;  ///< over the path's steps, from rest
};
[[nodiscard]] TableMotion table_motion(const std::vector<int>& p, Scalar delta_rad, Scalar dt_s);

/// Everything the JSON summary reports besides the plan itself.
struct SummaryRequest {
  const cell::CellModel* cell = nullptr;
  std::string cell_dir;
  std::string cell_fingerprint;  ///< hex
  const PlanSettings* settings = nullptr;
  const ScanPlan* plan = nullptr;  ///< plan->chosen >= 0
  std::size_t collision_pairs = 0;
  const PathClearance* scan_clearance = nullptr;
  const Transits* transits = nullptr;
  double verify_ms = 0.0;
  double total_ms = 0.0;
  double program_accel_pct = 100.0;
  std::string program;  ///< program file written, empty when none
  std::vector<std::string> pictures;
};
/// The summary --json writes (keys in docs/tools/vigil-plan.md).
[[nodiscard]] nlohmann::json plan_summary(const SummaryRequest& request);

/// The two pictures: the best map of all branches and the chosen branch's map, with the DP
/// and the ray shooting path drawn over both. OutputFailed with write_png's message.
[[nodiscard]] Status<PlanErrorInfo> write_plan_pictures(const ScanPlan& plan,
                                                        const std::filesystem::path& map_png,
                                                        const std::filesystem::path& branch_png);

}  // namespace vigil::planner
