// The steps of a vigil-plan run around plan_scan (see plan_run.hpp).
#include "vigil/planner/plan_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "vigil/cell/scene_from_cell.hpp"
#include "vigil/planner/map_image.hpp"

namespace vigil::planner {

Result<geometry::Scene, PlanErrorInfo> make_plan_scene(const cell::CellModel& cell,
                                                       const PlannerConfig& cfg) {
  auto scene = cell::scene_from_cell(cell);
  if (!scene) return PlanErrorInfo{PlanError::InvalidArgument, "scene: " + scene.error().message};
  scene->set_all_thresholds(cfg.d_low_m, cfg.d_high_m);
  for (const PairThreshold& t : cfg.pairs) {
    auto st = scene->set_link_pair_thresholds(t.link_a, t.link_b, t.d_low_m, t.d_high_m);
    if (!st) {
      return PlanErrorInfo{PlanError::InvalidArgument,
                           "pair " + t.link_a + "/" + t.link_b + ": " + st.error().message};
    }
  }
  return std::move(scene).value();
}

Result<TableLimits, PlanErrorInfo> plan_table_limits(const PlannerConfig& cfg,
                                                     const CellGeometry& geo,
                                                     const std::string& params_origin) {
  const std::size_t ti = static_cast<std::size_t>(geo.table_q_index());
  TableLimits table = cfg.settings.table;
  table.continuous = false;
  table.theta_min_rad = geo.table_min_rad();
  table.theta_max_rad = geo.table_max_rad();
  Scalar omega = cfg.table_speed_max_rad_s;
  Scalar alpha = cfg.table_accel_max_rad_s2;
  if (!(omega > 0.0) && cfg.controller_speed_deg_s.size() > ti) {
    omega = deg2rad(cfg.controller_speed_deg_s[ti]);
  }
  if (!(alpha > 0.0) && cfg.controller_accel_deg_s2.size() > ti) {
    alpha = deg2rad(cfg.controller_accel_deg_s2[ti]);
  }
  if (geo.table_speed_max_rad_s() > 0.0) {
    omega =
        omega > 0.0 ? std::min(omega, geo.table_speed_max_rad_s()) : geo.table_speed_max_rad_s();
  }
  if (!(omega > 0.0) || !(alpha > 0.0)) {
    return PlanErrorInfo{PlanError::InvalidArgument,
                         "no table speed/acceleration limit: set planner.table_speed_max_deg_s and "
                         "table_accel_max_deg_s2, or controller.joint_*_max in " +
                             params_origin};
  }
  table.omega_max_rad_s = omega;
  table.alpha_max_rad_s2 = alpha;
  return table;
}

std::vector<JointArray> subdivide_joint_moves(const JointArray& start,
                                              const std::vector<JointArray>& chain,
                                              Scalar max_step_rad) {
  std::vector<JointArray> out;
  JointArray prev = start;
  for (const JointArray& q : chain) {
    Scalar span = 0.0;
    for (std::size_t j = 0; j < kMaxJoints; ++j) span = std::max(span, std::abs(q[j] - prev[j]));
    const int n = std::max(1, static_cast<int>(std::ceil(span / max_step_rad)));
    for (int k = 1; k <= n; ++k) {
      JointArray m{};
      for (std::size_t j = 0; j < kMaxJoints; ++j) m[j] = prev[j] + (q[j] - prev[j]) * k / n;
      out.push_back(m);
    }
    prev = q;
  }
  return out;
}

Transits plan_transits(const CellGeometry& geo, DistanceProvider& distances, const ScanPlan& plan,
                       const TransitRequest& request) {
  const std::size_t ti = static_cast<std::size_t>(geo.table_q_index());
  const int branch = plan.branches[static_cast<std::size_t>(plan.chosen)].branch;
  const JointArray home = geo.home();
  const JointArray& q_first = plan.joints.q.front();
  const JointArray& q_last = plan.joints.q.back();
  auto approach = plan_transit(geo, distances, home, q_first,
                               geo.T_world_part(q_first[ti]) * plan.scan.T_part_tool.front(),
                               branch, request.margin_m);
  JointArray home_at_end = home;
  home_at_end[ti] = q_last[ti];
  auto retreat = plan_transit(geo, distances, home_at_end, q_last,
                              geo.T_world_part(q_last[ti]) * plan.scan.T_part_tool.back(), branch,
                              request.margin_m);
  Transits t;
  t.approach_clearance.min_distance_m = t.retreat_clearance.min_distance_m = -1.0;
  std::vector<JointArray> retreat_chain;
  if (approach) {
    t.approach = approach->q;  // ends at the scan's first point
    t.approach_clearance = approach->clearance;
  } else {
    t.approach_error = approach.error().message;
  }
  if (retreat) {
    // Reverse: q_last -> vias -> home_at_end (drop q_last itself, end at home).
    std::vector<JointArray> fwd{home_at_end};
    fwd.insert(fwd.end(), retreat->q.begin(), retreat->q.end());
    for (std::size_t k = fwd.size() - 1; k-- > 0;) retreat_chain.push_back(fwd[k]);
    t.retreat_clearance = retreat->clearance;
  } else {
    t.retreat_error = retreat.error().message;
  }
  t.approach = subdivide_joint_moves(home, t.approach, request.max_step_rad);
  t.retreat = subdivide_joint_moves(q_last, retreat_chain, request.max_step_rad);
  return t;
}

bool collision_free(const Transits& transits, const PathClearance& scan_clearance) {
  return transits.ok() && scan_clearance.min_distance_m > 0.0 && !scan_clearance.query_failed;
}

std::string collision_failure(const Transits& transits, const PathClearance& scan_clearance) {
  std::string why;
  if (transits.approach_error) why = "no approach from home (" + *transits.approach_error + ")";
  if (transits.retreat_error) {
    why += (why.empty() ? "" : "; ") + std::string("no retreat to home (") +
           *transits.retreat_error + ")";
  }
  if (scan_clearance.query_failed || !(scan_clearance.min_distance_m > 0.0)) {
    char b[200];
    std::snprintf(b, sizeof b, "the scan path touches an obstacle (%.1f mm, %s)",
                  1000.0 * scan_clearance.min_distance_m, scan_clearance.min_pair.c_str());
    why += (why.empty() ? "" : "; ") + std::string(b);
  }
  return why;
}

namespace {

/// "<kind> scan of '<part>', N steps of dt s, IK branch b (name)" and the path's f/clearance.
std::vector<std::string> program_comments(const ProgramRequest& r) {
  const ScanPlan& plan = *r.plan;
  const BranchPlan& chosen = plan.branches[static_cast<std::size_t>(plan.chosen)];
  std::ostringstream c;
  c << "vigil-plan: " << to_string(r.cfg->settings.scan.kind) << " scan of '" << r.cfg->part_link
    << "', " << plan.scan.size() << " steps of " << plan.scan.dt_s << " s, IK branch "
    << chosen.branch << " (" << branch_name(chosen.branch) << ")";
  std::ostringstream d;
  d << "path_min_f " << plan.joints.min_f << ", min clearance "
    << 1000.0 * r.scan_clearance->min_distance_m << " mm (" << r.scan_clearance->min_pair << ")";
  return {c.str(), d.str()};
}

}  // namespace

ProgramOptions plan_program_options(const ProgramRequest& r) {
  const PlannerConfig& cfg = *r.cfg;
  const std::size_t ti = static_cast<std::size_t>(r.geo->table_q_index());
  ProgramOptions po;
  po.dt_s = r.plan->scan.dt_s;
  po.table_index = r.geo->table_q_index();
  for (std::size_t j = 0; j < kArmJoints; ++j) po.qd_max_rad_s[j] = r.geo->arm().qd_max[j];
  po.qd_max_rad_s[ti] = r.geo->table_speed_max_rad_s();
  // The controller's limits at 100 % (params.yaml controller:), which SPEED/ACCEL scale.
  for (std::size_t j = 0; j < cfg.controller_speed_deg_s.size() && j < kMaxJoints; ++j) {
    if (cfg.controller_speed_deg_s[j] > 0.0)
      po.qd_max_rad_s[j] = deg2rad(cfg.controller_speed_deg_s[j]);
  }
  for (std::size_t j = 0; j < cfg.controller_accel_deg_s2.size() && j < kMaxJoints; ++j) {
    po.qdd_max_rad_s2[j] = deg2rad(cfg.controller_accel_deg_s2[j]);
  }
  // ACCEL: by default the table's acceleration in the program stays within the planner's.
  po.accel_pct = 100.0;
  if (r.accel_pct) {
    po.accel_pct = *r.accel_pct;
  } else if (po.qdd_max_rad_s2[ti] > 0.0) {
    po.accel_pct =
        std::clamp(100.0 * cfg.settings.table.alpha_max_rad_s2 / po.qdd_max_rad_s2[ti], 1.0, 100.0);
  }
  po.comments = program_comments(r);
  return po;
}

TableMotion table_motion(const std::vector<int>& p, Scalar delta_rad, Scalar dt_s) {
  const Scalar d = delta_rad;
  const Scalar dt = dt_s;
  Scalar w_max = 0.0, a_max = 0.0, a_sq = 0.0;
  int v_prev = 0;
  for (std::size_t t = 0; t + 1 < p.size(); ++t) {
    const int v = p[t + 1] - p[t];
    w_max = std::max(w_max, std::abs(v) * d / dt);
    const Scalar a = (v - v_prev) * d / (dt * dt);
    a_max = std::max(a_max, std::abs(a));
    a_sq += a * a;
    v_prev = v;
  }
  TableMotion m;
  m.theta_start_deg = rad2deg(p.front() * d);
  m.theta_end_deg = rad2deg(p.back() * d);
  m.speed_max_deg_s = rad2deg(w_max);
  m.accel_max_deg_s2 = rad2deg(a_max);
  m.accel_rms_deg_s2 =
      rad2deg(std::sqrt(a_sq / static_cast<double>(std::max<std::size_t>(1, p.size() - 1))));
  return m;
}

namespace {

nlohmann::json motion_json(const std::vector<int>& p, const ScanPlan& plan) {
  const TableMotion m = table_motion(p, plan.delta_rad, plan.scan.dt_s);
  return nlohmann::json{{"theta_start_deg", m.theta_start_deg},
                        {"theta_end_deg", m.theta_end_deg},
                        {"speed_max_deg_s", m.speed_max_deg_s},
                        {"accel_max_deg_s2", m.accel_max_deg_s2},
                        {"accel_rms_deg_s2", m.accel_rms_deg_s2}};
}

nlohmann::json clearance_json(const PathClearance& c) {
  if (c.samples == 0) return nlohmann::json(nullptr);  // not computed (the transit failed)
  return nlohmann::json{{"min_distance_mm", 1000.0 * c.min_distance_m},
                        {"min_pair", c.min_pair},
                        {"min_step", c.min_step},
                        {"samples", c.samples},
                        {"samples_below_d_low", c.below_d_low},
                        {"query_failed", c.query_failed}};
}

nlohmann::json branches_json(const ScanPlan& plan) {
  nlohmann::json branches = nlohmann::json::array();
  for (const BranchPlan& b : plan.branches) {
    nlohmann::json e{
        {"branch", b.branch},
        {"name", branch_name(b.branch)},
        {"feasible", b.feasible},
        {"map_max_f", plan.maps.branch[static_cast<std::size_t>(b.branch)].max_value()},
        {"ray_ms", b.ray_ms},
        {"dp_ms", b.dp_ms}};
    if (b.feasible) {
      e["ray_cost"] = b.ray.cost;
      e["ray_starts_succeeded"] = b.ray.starts_succeeded;
      e["ray_starts_tried"] = b.ray.starts_tried;
    } else {
      e["failure"] = b.failure;
    }
    if (b.dp) e["dp_cost"] = b.dp->cost;
    branches.push_back(e);
  }
  return branches;
}

/// Map, lattice and weights: what the plan was computed on.
void add_model_json(const SummaryRequest& r, nlohmann::json& j) {
  const PlanSettings& s = *r.settings;
  const ScanPlan& plan = *r.plan;
  j["map"] = {{"rows", s.theta_rows},
              {"cols", plan.scan.size()},
              {"cells", s.theta_rows * plan.scan.size()},
              {"ik_calls", plan.maps.ik_calls},
              {"evaluations", plan.maps.evaluations},
              {"full_evaluations", plan.maps.full_evaluations},
              {"forbidden_fraction", plan.maps.best.forbidden_fraction()},
              {"collision_pairs", r.collision_pairs}};
  j["lattice"] = {{"substeps", s.substeps},
                  {"delta_deg", rad2deg(plan.delta_rad)},
                  {"v_max_units", plan.v_max},
                  {"n_max_units", plan.n_max},
                  {"table_speed_max_deg_s", rad2deg(s.table.omega_max_rad_s)},
                  {"table_accel_max_deg_s2", rad2deg(s.table.alpha_max_rad_s2)}};
  j["weights"] = {{"k_a", s.weights.k_a}, {"k_omega", s.weights.k_omega}, {"k_f", s.weights.k_f}};
}

/// The chosen branch: its costs against the DP optimum, table motion and timings.
void add_chosen_json(const SummaryRequest& r, nlohmann::json& j) {
  const ScanPlan& plan = *r.plan;
  const BranchPlan& chosen = plan.branches[static_cast<std::size_t>(plan.chosen)];
  j["branch"] = chosen.branch;
  j["branch_name"] = branch_name(chosen.branch);
  j["path_min_f"] = plan.joints.min_f;
  j["path_min_f_step"] = plan.joints.min_f_step;
  j["path_min_map_f"] = chosen.ray_min_map_f;
  j["ray_cost"] = chosen.ray.cost;
  if (chosen.dp) {
    const Scalar dp_cost = chosen.dp->cost;
    j["dp_cost"] = dp_cost;
    j["cost_gap_to_optimum"] = dp_cost > 0.0 ? (chosen.ray.cost - dp_cost) / dp_cost : 0.0;
  } else {
    j["dp_cost"] = nullptr;
    j["cost_gap_to_optimum"] = nullptr;
  }
  j["table_path"] = {{"ray_shooting", motion_json(chosen.ray.p, plan)}};
  if (chosen.dp) j["table_path"]["dp"] = motion_json(chosen.dp->p, plan);
  j["timings_ms"] = {{"map_build", plan.map_ms},
                     {"ray_shooting", plan.ray_ms_total},
                     {"dp", plan.dp_ms_total},
                     {"ray_shooting_chosen_branch", chosen.ray_ms},
                     {"dp_chosen_branch", chosen.dp_ms},
                     {"verify", r.verify_ms},
                     {"total", r.total_ms}};
}

}  // namespace

nlohmann::json plan_summary(const SummaryRequest& r) {
  const ScanPlan& plan = *r.plan;
  nlohmann::json j;
  j["cell"] = r.cell->name;
  j["pattern"] = to_string(r.settings->scan.kind);
  j["steps"] = plan.scan.size();
  j["dt_s"] = plan.scan.dt_s;
  j["scan_duration_s"] = plan.scan.dt_s * static_cast<double>(plan.scan.size() - 1);
  add_model_json(r, j);
  add_chosen_json(r, j);
  j["branches"] = branches_json(plan);
  j["clearance"] = {{"scan", clearance_json(*r.scan_clearance)},
                    {"approach", clearance_json(r.transits->approach_clearance)},
                    {"retreat", clearance_json(r.transits->retreat_clearance)}};
  j["cell_dir"] = r.cell_dir;
  j["cell_fingerprint"] = r.cell_fingerprint;
  j["collision_free"] = collision_free(*r.transits, *r.scan_clearance);
  j["program_accel_pct"] = r.program_accel_pct;
  j["program_moves"] =
      r.transits->approach.size() + plan.joints.q.size() - 1 + r.transits->retreat.size();
  j["program"] = r.program;
  j["pictures"] = r.pictures;
  return j;
}

Status<PlanErrorInfo> write_plan_pictures(const ScanPlan& plan,
                                          const std::filesystem::path& map_png,
                                          const std::filesystem::path& branch_png) {
  const BranchPlan& chosen = plan.branches[static_cast<std::size_t>(plan.chosen)];
  std::vector<MapOverlay> overlays;
  if (!plan.dp_theta_rad.empty())
    overlays.push_back({plan.dp_theta_rad, {20, 90, 230}, "DP path (reference)"});
  overlays.push_back({plan.theta_rad, {230, 30, 30}, "planned path (ray shooting)"});
  MapImageOptions map_opts;
  map_opts.dt_s = plan.scan.dt_s;
  for (const auto& [file, map] :
       {std::pair{map_png, &plan.maps.best},
        std::pair{branch_png, &plan.maps.branch[static_cast<std::size_t>(chosen.branch)]}}) {
    map_opts.title = file == map_png ? "configuration map f(theta, t), best of all IK branches"
                                     : "configuration map f(theta, t), IK branch " +
                                           std::to_string(chosen.branch) + " (" +
                                           branch_name(chosen.branch) + ")";
    auto st = write_png(file, render_map(*map, overlays, map_opts));
    if (!st) return PlanErrorInfo{PlanError::OutputFailed, st.error().message};
  }
  return {};
}

}  // namespace vigil::planner
