// The steps of a vigil-plan run around plan_scan (plan_run.hpp): scene, table limits,
// transits and their sub-steps, program options, failure text, table motion, the summary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "reference_cell.hpp"
#include "vigil/cell/cell_model.hpp"
#include "vigil/planner/plan_run.hpp"
#include "vigil/planner/planner_config.hpp"
#include "vigil/planner/scene_distances.hpp"

namespace vigil::planner {
namespace {

const cell::CellModel& cell_model() { return testing::reference_cell(); }

/// The reference cell's own parameter file (controller limits, thresholds).
PlannerConfig reference_config() {
  PlannerConfig cfg;
  auto st = load_planner_config(cell::reference_cell_dir() / "params.yaml", cell_model(), cfg);
  EXPECT_TRUE(st.ok()) << st.error().message;
  return cfg;
}

Scalar max_joint_step(const JointArray& a, const JointArray& b) {
  Scalar m = 0.0;
  for (std::size_t j = 0; j < kMaxJoints; ++j) m = std::max(m, std::abs(a[j] - b[j]));
  return m;
}

TEST(PlanTableLimits, PlannersOwnLimitsAreCappedByTheUrdf) {
  auto geo = CellGeometry::from_cell(cell_model(), "part");
  ASSERT_TRUE(geo.ok());
  ASSERT_GT(geo->table_speed_max_rad_s(), 0.0);
  PlannerConfig cfg;
  cfg.table_speed_max_rad_s = 10.0 * geo->table_speed_max_rad_s();
  cfg.table_accel_max_rad_s2 = deg2rad(33.0);
  auto t = plan_table_limits(cfg, *geo, "p.yaml");
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_EQ(t->omega_max_rad_s, geo->table_speed_max_rad_s());
  EXPECT_EQ(t->alpha_max_rad_s2, deg2rad(33.0));
  EXPECT_FALSE(t->continuous);
  EXPECT_EQ(t->theta_min_rad, geo->table_min_rad());
  EXPECT_EQ(t->theta_max_rad, geo->table_max_rad());
}

TEST(PlanTableLimits, FallBackToTheControllersLimits) {
  auto geo = CellGeometry::from_cell(cell_model(), "part");
  ASSERT_TRUE(geo.ok());
  PlannerConfig cfg;
  const auto ti = static_cast<std::size_t>(geo->table_q_index());
  cfg.controller_speed_deg_s.assign(ti + 1, 0.0);
  cfg.controller_accel_deg_s2.assign(ti + 1, 0.0);
  cfg.controller_speed_deg_s[ti] = 1e-3;  // below the URDF's: kept
  cfg.controller_accel_deg_s2[ti] = 20.0;
  auto t = plan_table_limits(cfg, *geo, "p.yaml");
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_DOUBLE_EQ(t->omega_max_rad_s, deg2rad(1e-3));
  EXPECT_DOUBLE_EQ(t->alpha_max_rad_s2, deg2rad(20.0));
}

TEST(PlanTableLimits, NoAccelerationLimitIsAnErrorNamingTheFile) {
  auto geo = CellGeometry::from_cell(cell_model(), "part");
  ASSERT_TRUE(geo.ok());
  PlannerConfig cfg;  // no planner or controller limits; the URDF gives only a speed
  auto t = plan_table_limits(cfg, *geo, "cells/x/params.yaml");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().code, PlanError::InvalidArgument);
  EXPECT_NE(t.error().message.find("no table speed/acceleration limit"), std::string::npos);
  EXPECT_NE(t.error().message.find("cells/x/params.yaml"), std::string::npos);
}

TEST(MakePlanScene, AnUnknownPairIsRefusedNamingIt) {
  PlannerConfig cfg;
  cfg.pairs = {{"probe", "no_such_link", 0.01, 0.02}};
  auto scene = make_plan_scene(cell_model(), cfg);
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.error().code, PlanError::InvalidArgument);
  EXPECT_EQ(scene.error().message.rfind("pair probe/no_such_link: ", 0), 0U)
      << scene.error().message;
  cfg.pairs = {{"probe", "part", 0.01, 0.02}};
  EXPECT_TRUE(make_plan_scene(cell_model(), cfg).ok());
}

TEST(SubdivideJointMoves, StepsStayWithinTheLimitAndEndOnEachTarget) {
  const JointArray start{};
  JointArray a{};
  a[0] = deg2rad(25.0);  // 3 steps of 8.33 deg
  a[6] = deg2rad(-4.0);
  JointArray b = a;
  b[1] = deg2rad(5.0);  // 1 step
  const auto out = subdivide_joint_moves(start, {a, b, b}, deg2rad(10.0));
  ASSERT_EQ(out.size(), 3U + 1U + 1U);  // a move of zero length is still one step
  EXPECT_LT(max_joint_step(out[2], a), 1e-12);
  EXPECT_LT(max_joint_step(out[3], b), 1e-12);
  EXPECT_LT(max_joint_step(out[4], b), 1e-12);
  JointArray prev = start;
  for (const JointArray& q : out) {
    EXPECT_LE(max_joint_step(prev, q), deg2rad(10.0) + 1e-12);
    prev = q;
  }
  EXPECT_NEAR(out[0][0], deg2rad(25.0) / 3.0, 1e-12);  // on the joint-space line
  EXPECT_NEAR(out[0][6], deg2rad(-4.0) / 3.0, 1e-12);
  EXPECT_TRUE(subdivide_joint_moves(start, {}, deg2rad(10.0)).empty());
}

TEST(TableMotion, SpeedAndAccelerationFromRest) {
  // v = 1, 2, 0 units per step: accelerations 1, 1, -2 units per step^2.
  const Scalar d = 0.01;
  const Scalar dt = 0.5;
  const TableMotion m = table_motion({0, 1, 3, 3}, d, dt);
  EXPECT_DOUBLE_EQ(m.theta_start_deg, 0.0);
  EXPECT_NEAR(m.theta_end_deg, rad2deg(0.03), 1e-12);
  EXPECT_NEAR(m.speed_max_deg_s, rad2deg(2 * d / dt), 1e-12);
  const Scalar a1 = d / (dt * dt);
  EXPECT_NEAR(m.accel_max_deg_s2, rad2deg(2 * a1), 1e-12);
  EXPECT_NEAR(m.accel_rms_deg_s2, rad2deg(std::sqrt(6 * a1 * a1 / 3)), 1e-12);
  const TableMotion still = table_motion({5}, d, dt);
  EXPECT_EQ(still.speed_max_deg_s, 0.0);
  EXPECT_EQ(still.accel_rms_deg_s2, 0.0);
}

TEST(CollisionFailure, NamesEveryReason) {
  Transits t;
  PathClearance scan;
  scan.min_distance_m = 0.004;
  scan.min_pair = "probe/part";
  EXPECT_TRUE(collision_free(t, scan));
  EXPECT_EQ(collision_failure(t, scan), "");
  t.retreat_error = "blocked";
  EXPECT_FALSE(collision_free(t, scan));
  EXPECT_EQ(collision_failure(t, scan), "no retreat to home (blocked)");
  t.approach_error = "too close";
  scan.min_distance_m = -0.0012;
  EXPECT_EQ(collision_failure(t, scan),
            "no approach from home (too close); no retreat to home (blocked); the scan path "
            "touches an obstacle (-1.2 mm, probe/part)");
  t = Transits{};
  scan.min_distance_m = 0.004;
  scan.query_failed = true;  // a failed query is a collision
  EXPECT_FALSE(collision_free(t, scan));
  EXPECT_EQ(collision_failure(t, scan), "the scan path touches an obstacle (4.0 mm, probe/part)");
}

/// A small plan on the reference cell (no collision constraint in the map, the real scene for
/// transits and clearance).
struct SmallPlan {
  PlannerConfig cfg = reference_config();
  Result<CellGeometry, PlanErrorInfo> geo = CellGeometry::from_cell(cell_model(), "part");
  Result<geometry::Scene, PlanErrorInfo> scene = make_plan_scene(cell_model(), cfg);
  Result<ScanPlan, PlanErrorInfo> plan = PlanErrorInfo{PlanError::InvalidArgument, "not run"};

  SmallPlan() {
    if (!geo || !scene) return;
    cfg.settings.theta_rows = 72;
    cfg.settings.scan.passes = 1;
    cfg.settings.scan.ring_z_low_m = cfg.settings.scan.ring_z_high_m = 0.08;
    cfg.settings.scan.dt_s = 1.0;
    cfg.settings.run_dp = false;
    auto table = plan_table_limits(cfg, *geo, "params.yaml");
    if (!table) return;
    cfg.settings.table = *table;
    ConstraintSet cs = make_constraints(cfg, geo->arm(), nullptr);
    plan = plan_scan(*geo, cfg.settings, cs);
  }
};

TEST(PlanRun, TransitsProgramOptionsAndSummaryOfASmallPlan) {
  SmallPlan sp;
  ASSERT_TRUE(sp.geo.ok() && sp.scene.ok());
  ASSERT_TRUE(sp.plan.ok()) << sp.plan.error().message;
  ASSERT_GE(sp.plan->chosen, 0) << sp.plan->failure;
  const ScanPlan& plan = *sp.plan;
  SceneDistances distances(*sp.scene);
  const Transits tr = plan_transits(*sp.geo, distances, plan);
  ASSERT_TRUE(tr.ok()) << tr.approach_error.value_or("") << tr.retreat_error.value_or("");
  // home -> scan start and scan end -> home at the end angle, in steps of at most 10 deg.
  ASSERT_FALSE(tr.approach.empty());
  ASSERT_FALSE(tr.retreat.empty());
  EXPECT_LT(max_joint_step(tr.approach.back(), plan.joints.q.front()), 1e-9);
  JointArray home_at_end = sp.geo->home();
  const auto ti = static_cast<std::size_t>(sp.geo->table_q_index());
  home_at_end[ti] = plan.joints.q.back()[ti];
  EXPECT_LT(max_joint_step(tr.retreat.back(), home_at_end), 1e-9);
  JointArray prev = sp.geo->home();
  for (const JointArray& q : tr.approach) {
    EXPECT_LE(max_joint_step(prev, q), deg2rad(10.0) + 1e-9);
    prev = q;
  }
  EXPECT_GT(tr.approach_clearance.samples, 0U);
  EXPECT_GT(tr.approach_clearance.min_distance_m, 0.005 - 1e-12);  // the transit margin

  const PathClearance scan_clear = check_clearance(distances, plan.joints.q, 8);
  ProgramOptions po = plan_program_options({&sp.cfg, &*sp.geo, &plan, &scan_clear, {}});
  ASSERT_GT(po.qdd_max_rad_s2[ti], 0.0);
  EXPECT_DOUBLE_EQ(po.accel_pct, std::clamp(100.0 * sp.cfg.settings.table.alpha_max_rad_s2 /
                                                po.qdd_max_rad_s2[ti],
                                            1.0, 100.0));
  ASSERT_EQ(po.comments.size(), 2U);
  EXPECT_NE(po.comments[0].find("cylindrical scan of 'part'"), std::string::npos) << po.comments[0];
  EXPECT_EQ(po.comments[1].rfind("path_min_f ", 0), 0U);
  EXPECT_EQ(po.table_index, sp.geo->table_q_index());
  po = plan_program_options({&sp.cfg, &*sp.geo, &plan, &scan_clear, 42.0});
  EXPECT_EQ(po.accel_pct, 42.0);

  SummaryRequest sr{&cell_model(),
                    "dir",
                    "abc",
                    &sp.cfg.settings,
                    &plan,
                    7,
                    &scan_clear,
                    &tr,
                    1.0,
                    2.0,
                    po.accel_pct,
                    "out/plan.prg",
                    {"a.png", "b.png"}};
  nlohmann::json j = plan_summary(sr);  // not const: a missing key reads as null
  const BranchPlan& chosen = plan.branches[static_cast<std::size_t>(plan.chosen)];
  EXPECT_EQ(j["steps"], plan.scan.size());
  EXPECT_EQ(j["branch"], chosen.branch);
  EXPECT_EQ(j["map"]["collision_pairs"], 7);
  EXPECT_EQ(j["program_moves"], tr.approach.size() + plan.joints.q.size() - 1 + tr.retreat.size());
  EXPECT_EQ(j["collision_free"], collision_free(tr, scan_clear));
  EXPECT_TRUE(j["dp_cost"].is_null());  // DP not run
  EXPECT_FALSE(j["table_path"].contains("dp"));
  EXPECT_DOUBLE_EQ(j["table_path"]["ray_shooting"]["theta_start_deg"].get<double>(),
                   rad2deg(chosen.ray.p.front() * plan.delta_rad));
  EXPECT_EQ(j["branches"].size(), plan.branches.size());
  EXPECT_EQ(j["clearance"]["approach"]["samples"], tr.approach_clearance.samples);
  EXPECT_EQ(j["program_accel_pct"], 42.0);
  EXPECT_EQ(j["pictures"][1], "b.png");

  const auto dir = std::filesystem::temp_directory_path() / "vigil_plan_run_pictures";
  std::filesystem::create_directories(dir);
  EXPECT_TRUE(write_plan_pictures(plan, dir / "m.png", dir / "b.png").ok());
  EXPECT_TRUE(std::filesystem::exists(dir / "b.png"));
  auto bad = write_plan_pictures(plan, dir / "missing" / "m.png", dir / "b.png");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, PlanError::OutputFailed);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vigil::planner
