#include "vigil/planner/planner_config.hpp"

#include <array>
#include <string_view>

#include "vigil/params/controller_sections.hpp"

namespace vigil::planner {
namespace {

using config::Range;

Scalar deg(config::Reader& r, std::string_view key, Scalar fallback_rad, const Range& range) {
  return deg2rad(r.number(key, rad2deg(fallback_rad), range));
}

/// The scan: pattern, part, raster or rings, standoff, roll, speed and time step.
void read_scan(config::Reader& r, PlannerConfig& cfg) {
  ScanParams& scan = cfg.settings.scan;
  static constexpr std::array<std::string_view, 3> kPatterns{"grid", "cylindrical", "spherical"};
  scan.kind =
      static_cast<PatternKind>(r.choice("pattern", kPatterns, static_cast<std::size_t>(scan.kind)));
  cfg.part_link = r.text("part_link", cfg.part_link);
  scan.part_radius_m = r.number("part_radius_m", scan.part_radius_m, ranges::kPartSizeM);
  scan.part_height_m = r.number("part_height_m", scan.part_height_m, ranges::kPartSizeM);
  const auto grid =
      r.numbers("grid_size_m", 2, 2, ranges::kGridSizeM, {scan.grid_size_x_m, scan.grid_size_y_m});
  if (grid.size() == 2) {
    scan.grid_size_x_m = grid[0];
    scan.grid_size_y_m = grid[1];
  }
  scan.passes = static_cast<int>(r.integer("passes", scan.passes, ranges::kPasses));
  scan.standoff_m = r.number("standoff_m", scan.standoff_m, ranges::kStandoffM);
  const auto rings =
      r.numbers("ring_z_m", 2, 2, ranges::kRingZM, {scan.ring_z_low_m, scan.ring_z_high_m});
  if (rings.size() == 2) {
    scan.ring_z_low_m = rings[0];
    scan.ring_z_high_m = rings[1];
  }
  const auto el = r.numbers("elevation_deg", 2, 2, ranges::kElevationDeg,
                            {rad2deg(scan.elevation_min_rad), rad2deg(scan.elevation_max_rad)});
  if (el.size() == 2) {
    if (el[0] > el[1]) r.fail("elevation_deg", config::ConfigError::InvalidValue, "min above max");
    scan.elevation_min_rad = deg2rad(el[0]);
    scan.elevation_max_rad = deg2rad(el[1]);
  }
  scan.tool_roll_rad = deg(r, "tool_roll_deg", scan.tool_roll_rad, ranges::kToolRollDeg);
  scan.speed_m_s = r.number("speed_m_s", scan.speed_m_s, ranges::kSpeedMS);
  scan.dt_s = r.number("dt_s", scan.dt_s, ranges::kDtS);
}

/// The map (rows, sub-steps, the table's limits) and the planner (weights, ray, DP).
void read_map_and_planner(config::Reader& r, PlannerConfig& cfg) {
  PlanSettings& s = cfg.settings;
  s.theta_rows = static_cast<std::size_t>(
      r.integer("theta_rows", static_cast<std::int64_t>(s.theta_rows), ranges::kThetaRows));
  s.substeps = static_cast<int>(r.integer("substeps", s.substeps, ranges::kSubsteps));
  cfg.table_speed_max_rad_s =
      deg(r, "table_speed_max_deg_s", cfg.table_speed_max_rad_s, ranges::kTableSpeedDegS);
  cfg.table_accel_max_rad_s2 =
      deg(r, "table_accel_max_deg_s2", cfg.table_accel_max_rad_s2, ranges::kTableAccelDegS2);
  s.weights.k_a = r.number("k_a", s.weights.k_a, ranges::kWeight);
  s.weights.k_omega = r.number("k_omega", s.weights.k_omega, ranges::kWeight);
  s.weights.k_f = r.number("k_f", s.weights.k_f, ranges::kWeight);
  s.ray.horizon = static_cast<std::size_t>(
      r.integer("horizon_steps", static_cast<std::int64_t>(s.ray.horizon), ranges::kHorizonSteps));
  s.ray.start_stride = static_cast<std::size_t>(r.integer(
      "start_stride", static_cast<std::int64_t>(s.ray.start_stride), ranges::kStartStride));
  s.dp.start_stride = s.ray.start_stride;
  s.run_dp = r.boolean("run_dp", s.run_dp);
}

/// The constraints' gammas, how pair factors combine, and the default clearance band.
void read_constraints(config::Reader& r, PlannerConfig& cfg) {
  const auto jg = r.numbers("joint_gamma", 6, 6, ranges::kGamma,
                            {cfg.joint_gamma.begin(), cfg.joint_gamma.end()});
  if (jg.size() == 6) std::copy(jg.begin(), jg.end(), cfg.joint_gamma.begin());
  cfg.collision_gamma = r.number("collision_gamma", cfg.collision_gamma, ranges::kGamma);
  static constexpr std::array<std::string_view, 2> kCombine{"product", "min"};
  cfg.pair_combine = static_cast<PairCombine>(
      r.choice("pair_combine", kCombine, static_cast<std::size_t>(cfg.pair_combine)));
  cfg.d_low_m = 1e-3 * r.number("d_low_mm", 1e3 * cfg.d_low_m, {-1000.0, 1000.0, "mm"});
  cfg.d_high_m = 1e-3 * r.number("d_high_mm", 1e3 * cfg.d_high_m, {-1000.0, 1000.0, "mm"});
  if (cfg.d_high_m < cfg.d_low_m)
    r.fail("d_high_mm", config::ConfigError::InvalidValue, "d_high_mm is below d_low_mm");
}

/// `singularity:`: the three low/high ramps and gamma.
void read_singularity(config::Reader& r, SingularityParams& sp) {
  config::Reader sing = r.section("singularity");
  auto ramp = [&](std::string_view key, Scalar& lo, Scalar& hi, Scalar max) {
    const auto v = sing.numbers(key, 2, 2, {0.0, max}, {lo, hi});
    if (v.size() != 2) return;
    if (v[0] > v[1]) sing.fail(key, config::ConfigError::InvalidValue, "low above high");
    lo = v[0];
    hi = v[1];
  };
  ramp("shoulder_m", sp.shoulder_low_m, sp.shoulder_high_m, 2.0);
  ramp("elbow_sin", sp.elbow_low_sin, sp.elbow_high_sin, 1.0);
  ramp("wrist_sin", sp.wrist_low_sin, sp.wrist_high_sin, 1.0);
  sp.gamma = sing.number("gamma", sp.gamma, {0.0, 100.0});
}

/// `pairs:`: per-pair clearance bands.
void read_pairs(config::Reader& r, std::vector<PairThreshold>& pairs) {
  for (config::Reader& p : r.list("pairs", 0, 256)) {
    PairThreshold t;
    t.link_a = p.text("a", "", true);
    t.link_b = p.text("b", "", true);
    t.d_low_m = 1e-3 * p.number("d_low_mm", 0.0, {-1000.0, 1000.0, "mm"}, true);
    t.d_high_m = 1e-3 * p.number("d_high_mm", 0.0, {-1000.0, 1000.0, "mm"}, true);
    if (t.d_high_m < t.d_low_m)
      p.fail("d_high_mm", config::ConfigError::InvalidValue, "d_high_mm is below d_low_mm");
    pairs.push_back(t);
  }
}

}  // namespace

void read_planner_section(config::Reader& r, PlannerConfig& cfg) {
  read_scan(r, cfg);
  read_map_and_planner(r, cfg);
  read_constraints(r, cfg);
  read_singularity(r, cfg.singularity);
  read_pairs(r, cfg.pairs);
}

namespace {

/// One strict parse: `planner:` and the controller's sections, every key consumed.
Status<config::ConfigErrorInfo> load_from(config::ConfigResult<config::Reader> parsed,
                                          const cell::CellModel& cell, PlannerConfig& cfg) {
  if (!parsed) return parsed.error();
  config::Reader& root = parsed.value();
  config::Reader planner = root.section("planner");
  read_planner_section(planner, cfg);
  // The controller's sections through the reader every executable shares (common/params): the
  // same keys, ranges and errors as vigil-controller, vigil-watchdog and vigil-check.
  const params::CellLimits limits = params::cell_limits(cell);
  const params::ControllerSections s = params::read_controller_sections(root, limits);
  cfg.controller_speed_deg_s.clear();
  cfg.controller_accel_deg_s2.clear();
  for (std::size_t j = 0; j < limits.dof; ++j) {
    cfg.controller_speed_deg_s.push_back(rad2deg(s.qd_max_rad_s[j]));
    cfg.controller_accel_deg_s2.push_back(rad2deg(s.qdd_max_rad_s2[j]));
  }
  root.skip_known_sections();
  return root.finish();
}

}  // namespace

Status<config::ConfigErrorInfo> load_planner_config(const std::filesystem::path& file,
                                                    const cell::CellModel& cell,
                                                    PlannerConfig& cfg) {
  return load_from(config::Reader::from_file(file), cell, cfg);
}

Status<config::ConfigErrorInfo> load_planner_config_text(const std::string& text,
                                                         const std::string& origin,
                                                         const cell::CellModel& cell,
                                                         PlannerConfig& cfg) {
  return load_from(config::Reader::from_string(text, origin), cell, cfg);
}

ConstraintSet make_constraints(const PlannerConfig& cfg, const kinematics::ArmKinematics& arm,
                               DistanceProvider* distances) {
  ConstraintSet set;
  set.add(std::make_unique<JointLimitConstraint>(arm.q_min, arm.q_max, cfg.joint_gamma));
  set.add(std::make_unique<SingularityConstraint>(arm, cfg.singularity));
  if (distances) {
    set.add(
        std::make_unique<CollisionConstraint>(*distances, cfg.collision_gamma, cfg.pair_combine));
  }
  return set;
}

}  // namespace vigil::planner
