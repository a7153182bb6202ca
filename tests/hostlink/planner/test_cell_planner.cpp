// Cell-level planning on the reference cell: IK branches and singularity distances, maps
// against an independent evaluation, joint paths, transits, program text, config section.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <set>

#include "reference_cell.hpp"
#include "vigil/cell/cell_model.hpp"
#include "vigil/planner/planner_config.hpp"
#include "vigil/planner/program_writer.hpp"
#include "vigil/planner/scan_planner.hpp"

namespace vigil::planner {
namespace {

using testing::reference_cell;

ArmJoints deg(std::initializer_list<double> d) {
  ArmJoints q{};
  std::size_t i = 0;
  for (double v : d) q[i++] = deg2rad(v);
  return q;
}

TEST(ArmPosture, SingularityDistancesVanishAtTheSingularities) {
  const auto& arm = reference_cell().arm;
  // Wrist singular: q5 = 0.
  EXPECT_NEAR(arm_posture(arm, deg({10, -60, 200, 30, 0, 10})).wrist_sin, 0.0, 1e-12);
  EXPECT_NEAR(arm_posture(arm, deg({10, -60, 200, 30, 90, 10})).wrist_sin, 1.0, 1e-12);
  // Elbow stretched: q3 = 180 - atan2(d4, a3) (docs/cell.md).
  const double q3s = 180.0 - rad2deg(std::atan2(arm.dh.d4, arm.dh.a3));
  EXPECT_NEAR(arm_posture(arm, deg({0, -60, q3s, 0, 45, 0})).elbow_sin, 0.0, 1e-9);
  EXPECT_GT(arm_posture(arm, deg({0, -60, q3s + 30, 0, 45, 0})).elbow_sin, 0.45);
  // Shoulder: distance of the wrist centre from the J1 axis, by hand at home
  // (upper arm up, forearm forward): a1 + d4 horizontally... computed from FK here.
  const ArmJoints home = deg({0, -90, 180, 0, 90, 0});
  const Iso3 fl = arm.flange_pose(home);
  const Vec3 wc = fl.translation() - arm.dh.d6 * fl.linear().col(2);
  const Vec3 r = wc - arm.T_world_base.translation();
  EXPECT_NEAR(arm_posture(arm, home).shoulder_m, std::hypot(r.x(), r.y()), 1e-12);
}

TEST(ArmPosture, TheEightIkSolutionsHaveEightBranches) {
  const auto& arm = reference_cell().arm;
  std::mt19937 rng(3);
  int full = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    ArmJoints q{};
    for (std::size_t j = 0; j < 6; ++j) {
      q[j] = 0.5 * (arm.q_min[j] + arm.q_max[j]) + 0.4 * (arm.q_max[j] - arm.q_min[j]) * u(rng);
    }
    const auto sols = arm.solve(arm.tool_pose(q));
    std::set<int> branches;
    for (const ArmJoints& s : sols.q) branches.insert(arm_posture(arm, s).branch);
    EXPECT_EQ(branches.size(), sols.q.size()) << "two solutions share a branch";
    // The seed's own branch is among them.
    EXPECT_TRUE(branches.count(arm_posture(arm, q).branch));
    full += sols.q.size() == 8 ? 1 : 0;
  }
  EXPECT_GT(full, 0);
}

/// Distances: the flange's height above z = 0.20 m (one pair, ramp up to 0.15 m),
/// independent of the Scene.
class HeightDistances final : public DistanceProvider {
 public:
  explicit HeightDistances(const kinematics::ArmKinematics& arm)
      : arm_(arm), pairs_{{"flange/plane", 0.0, 0.15}} {}
  [[nodiscard]] std::span<const Pair> pairs() const noexcept override { return pairs_; }
  [[nodiscard]] bool distances(const JointArray& q, std::span<Scalar> out) override {
    ArmJoints a{};
    std::copy_n(q.begin(), 6, a.begin());
    out[0] = arm_.flange_pose(a).translation().z() - 0.20;
    return true;
  }

 private:
  const kinematics::ArmKinematics& arm_;
  std::vector<Pair> pairs_;
};

PlannerConfig small_config() {
  PlannerConfig cfg;
  ScanParams& p = cfg.settings.scan;
  p.kind = PatternKind::Cylindrical;
  p.part_radius_m = 0.085;
  p.part_height_m = 0.12;
  p.passes = 1;
  p.standoff_m = 0.0;
  p.ring_z_low_m = p.ring_z_high_m = 0.08;
  p.speed_m_s = 0.05;
  p.dt_s = 1.0;  // 0.05 m per step: 11 steps per ring, the table near 33 deg/s
  cfg.joint_gamma = {0.5, 0.5, 0.5, 0.5, 0.5, 0.2};
  return cfg;
}

TEST(BuildMaps, EachCellIsTheBestSolutionOfItsBranch) {
  const auto& cell = reference_cell();
  auto geo = CellGeometry::from_cell(cell, "part");
  ASSERT_TRUE(geo.ok()) << geo.error().message;
  PlannerConfig cfg = small_config();
  HeightDistances dist(geo->arm());
  ConstraintSet cs = make_constraints(cfg, geo->arm(), &dist);
  auto scan = make_scan(cfg.settings.scan);
  ASSERT_TRUE(scan.ok());
  const std::size_t rows = 24;
  const BranchMaps maps = build_maps(*geo, *scan, rows, cs);
  ASSERT_EQ(maps.branch.size(), 8U);
  EXPECT_EQ(maps.ik_calls, rows * scan->size());
  // Independent evaluation: eq. 3 as the product of the three factor functions.
  JointLimitConstraint jl(geo->arm().q_min, geo->arm().q_max, cfg.joint_gamma);
  SingularityConstraint sg(geo->arm(), cfg.singularity);
  CollisionConstraint cc(dist, cfg.collision_gamma, cfg.pair_combine);
  std::size_t nonzero = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    const Scalar theta = 2 * kPi * r / rows;
    for (std::size_t c = 0; c < scan->size(); ++c) {
      std::array<float, 8> expect{};
      const auto sols = geo->arm().solve(geo->T_world_part(theta) * scan->T_part_tool[c]);
      for (const ArmJoints& s : sols.q) {
        const JointArray q = geo->joints(s, theta);
        const float f = static_cast<float>(jl.evaluate(q) * sg.evaluate(q) * cc.evaluate(q));
        auto& e = expect[static_cast<std::size_t>(arm_posture(geo->arm(), s).branch)];
        e = std::max(e, f);
      }
      float best = 0.0F;
      for (int b = 0; b < 8; ++b) {
        EXPECT_NEAR(maps.branch[b].at(r, c), expect[b], 1e-6) << "row " << r << " col " << c;
        best = std::max(best, expect[b]);
      }
      EXPECT_NEAR(maps.best.at(r, c), best, 1e-6);
      nonzero += best > 0.0F ? 1 : 0;
    }
  }
  // The map has both reachable and forbidden cells (the arm cannot reach the far side).
  EXPECT_GT(nonzero, 0U);
  EXPECT_LT(nonzero, rows * scan->size());
}

TEST(PlanScan, SmallScanGivesAContinuousJointPathAboveZero) {
  const auto& cell = reference_cell();
  auto geo = CellGeometry::from_cell(cell, "part");
  ASSERT_TRUE(geo.ok());
  PlannerConfig cfg = small_config();
  HeightDistances dist(geo->arm());
  ConstraintSet cs = make_constraints(cfg, geo->arm(), &dist);
  PlanSettings s = cfg.settings;
  s.theta_rows = 72;
  s.substeps = 2;
  s.table.continuous = false;
  s.table.theta_min_rad = geo->table_min_rad();
  s.table.theta_max_rad = geo->table_max_rad();
  s.table.omega_max_rad_s = deg2rad(45);
  s.table.alpha_max_rad_s2 = deg2rad(45);
  auto plan = plan_scan(*geo, s, cs);
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  ASSERT_GE(plan->chosen, 0) << plan->failure;
  const BranchPlan& bp = plan->branches[static_cast<std::size_t>(plan->chosen)];
  ASSERT_TRUE(bp.dp.has_value());
  EXPECT_LE(bp.dp->cost, bp.ray.cost * (1 + 1e-12));
  ASSERT_EQ(plan->joints.q.size(), plan->scan.size());
  EXPECT_GT(plan->joints.min_f, 0.0);
  for (std::size_t t = 0; t < plan->joints.q.size(); ++t) {
    const JointArray& q = plan->joints.q[t];
    EXPECT_NEAR(q[6], plan->theta_rad[t], 1e-12);
    ArmJoints a{};
    std::copy_n(q.begin(), 6, a.begin());
    EXPECT_EQ(arm_posture(geo->arm(), a).branch, bp.branch);
    // The TCP is on the scan pose.
    const Iso3 want = geo->T_world_part(q[6]) * plan->scan.T_part_tool[t];
    EXPECT_LT((geo->arm().tool_pose(a).translation() - want.translation()).norm(), 1e-6);
    if (t > 0) {
      for (std::size_t j = 0; j < 6; ++j) {
        EXPECT_LT(std::abs(q[j] - plan->joints.q[t - 1][j]), deg2rad(60)) << "jump at " << t;
      }
    }
  }
  // Table limits of the lattice hold on the chosen path.
  for (std::size_t t = 1; t + 1 < plan->theta_rad.size(); ++t) {
    const Scalar w0 = (plan->theta_rad[t] - plan->theta_rad[t - 1]) / s.scan.dt_s;
    const Scalar w1 = (plan->theta_rad[t + 1] - plan->theta_rad[t]) / s.scan.dt_s;
    EXPECT_LE(std::abs(w1), s.table.omega_max_rad_s * (1 + 1e-9));
    EXPECT_LE(std::abs(w1 - w0) / s.scan.dt_s, s.table.alpha_max_rad_s2 * (1 + 1e-9));
  }
  // Clearance check along the path (the height pair): positive.
  const PathClearance pc = check_clearance(dist, plan->joints.q, 4);
  EXPECT_GT(pc.min_distance_m, 0.0);
  EXPECT_EQ(pc.samples, 4 * (plan->joints.q.size() - 1) + 1);
}

TEST(CellGeometry, RejectsAMissingPartLink) {
  auto geo = CellGeometry::from_cell(reference_cell(), "no_such_link");
  ASSERT_FALSE(geo.ok());
  EXPECT_NE(geo.error().message.find("no_such_link"), std::string::npos);
}

TEST(ProgramWriter, WritesMovesInDegreesWithSpeedsThatMeetTheStep) {
  ProgramOptions o;
  o.dt_s = 0.5;
  o.table_index = 6;
  o.qd_max_rad_s.fill(deg2rad(100));
  JointArray a{};
  JointArray b{};
  b[0] = deg2rad(10);  // 10 deg in 0.5 s = 20 deg/s = 20 %
  b[6] = deg2rad(-5);
  EXPECT_NEAR(speed_for_step(a, b, o), 20.0, 1e-9);
  JointArray c = b;
  c[1] = deg2rad(200);  // beyond 100 %: clamped
  EXPECT_EQ(speed_for_step(b, c, o), 100.0);
  EXPECT_EQ(speed_for_step(a, a, o), o.min_speed_pct);
  o.comments = {"hello"};
  const std::string text = make_program({a}, {a, b}, {a}, o);
  EXPECT_EQ(text.rfind(".PROGRAM scan()\n; hello\n", 0), 0U);
  EXPECT_NE(
      text.find(
          "SPEED 20.0\nMOVE #PPOINT(10.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000, -5.0000)\n"),
      std::string::npos);
  EXPECT_EQ(text.substr(text.size() - 5), ".END\n");
  // approach (1) + scan steps after the first (1) + retreat (1)
  std::size_t moves = 0;
  for (std::size_t p = text.find("MOVE "); p != std::string::npos; p = text.find("MOVE ", p + 1))
    ++moves;
  EXPECT_EQ(moves, 3U);
}

TEST(PlannerConfig, ReadsThePlannerSectionStrictly) {
  const auto file = std::filesystem::temp_directory_path() / "vigil_planner_cfg.yaml";
  {
    std::ofstream f(file);
    f << "controller:\n  cycle_ms: 16\nplanner:\n  pattern: spherical\n  passes: 4\n"
         "  k_a: 2.5\n  joint_gamma: [1, 1, 1, 1, 1, 0.1]\n  singularity:\n    wrist_sin: [0.1, "
         "0.4]\n"
         "  pairs:\n    - {a: probe, b: part, d_low_mm: 10, d_high_mm: 30}\n";
  }
  PlannerConfig cfg;
  auto st = load_planner_config(file, reference_cell(), cfg);
  ASSERT_TRUE(st.ok()) << st.error().message;
  EXPECT_EQ(cfg.settings.scan.kind, PatternKind::Spherical);
  EXPECT_EQ(cfg.settings.scan.passes, 4);
  EXPECT_EQ(cfg.settings.weights.k_a, 2.5);
  EXPECT_EQ(cfg.joint_gamma[5], 0.1);
  EXPECT_EQ(cfg.singularity.wrist_high_sin, 0.4);
  ASSERT_EQ(cfg.pairs.size(), 1U);
  EXPECT_EQ(cfg.pairs[0].link_b, "part");
  EXPECT_NEAR(cfg.pairs[0].d_high_m, 0.030, 1e-15);
  {
    std::ofstream f(file);
    f << "planner:\n  passes: 3\n  pases: 4\n";
  }
  PlannerConfig bad;
  auto typo = load_planner_config(file, reference_cell(), bad);
  ASSERT_FALSE(typo.ok());
  EXPECT_EQ(typo.error().code, config::ConfigError::UnknownKey);
  EXPECT_NE(typo.error().message.find("pases"), std::string::npos);
  {
    std::ofstream f(file);
    f << "planner:\n  d_low_mm: 50\n  d_high_mm: 10\n";
  }
  auto inconsistent = load_planner_config(file, reference_cell(), bad);
  ASSERT_FALSE(inconsistent.ok());
  EXPECT_EQ(inconsistent.error().code, config::ConfigError::InvalidValue);
  std::filesystem::remove(file);
}

TEST(PlannerConfig, ReadsTheControllerSectionsThroughTheSharedReader) {
  // Every key of controller: is the shared reader's: an unknown one (the planner's own reader
  // used to skip it) is refused with file:line, and ranges are the controller's.
  PlannerConfig cfg;
  auto typo = load_planner_config_text(
      "planner:\n  passes: 3\ncontroller:\n  cycle_ms: 16\n  cylce_ms: 16\n", "p.yaml",
      reference_cell(), cfg);
  ASSERT_FALSE(typo.ok());
  EXPECT_EQ(typo.error().code, config::ConfigError::UnknownKey);
  EXPECT_NE(typo.error().message.find("p.yaml:5:3: controller.cylce_ms: unknown key"),
            std::string::npos)
      << typo.error().message;
  auto range =
      load_planner_config_text("controller:\n  cycle_ms: 0\n", "p.yaml", reference_cell(), cfg);
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.error().message.find("p.yaml:2:"), std::string::npos) << range.error().message;
  // The other controller sections are checked too (they were skipped unread before).
  auto link = load_planner_config_text("link:\n  publish_every_cycles: 500\n", "p.yaml",
                                       reference_cell(), cfg);
  ASSERT_FALSE(link.ok());
  EXPECT_NE(link.error().message.find("link.publish_every_cycles"), std::string::npos)
      << link.error().message;
  // The joint limits are those the controller uses: the file's, else the cell's.
  PlannerConfig ok;
  auto st = load_planner_config_text(
      "controller:\n  joint_speed_max_deg_s: [100, 100, 100, 100, 100, 100, 45]\n", "p.yaml",
      reference_cell(), ok);
  ASSERT_TRUE(st.ok()) << st.error().message;
  ASSERT_EQ(ok.controller_speed_deg_s.size(), reference_cell().tree.dof);
  EXPECT_NEAR(ok.controller_speed_deg_s[6], 45.0, 1e-9);
  ASSERT_EQ(ok.controller_accel_deg_s2.size(), reference_cell().tree.dof);
  EXPECT_GT(ok.controller_accel_deg_s2[6], 0.0);
}

}  // namespace
}  // namespace vigil::planner
