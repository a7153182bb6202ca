// params.yaml: the reference file parses; every bad key or value names key and line.
#include <gtest/gtest.h>

#include <filesystem>

#include "vigil/params/controller_params.hpp"

namespace vigil::params {
namespace {

/// A cell without files: the Viper limits plus a table joint.
cell::CellModel synthetic_cell() {
  cell::CellModel c;
  const double lo[6] = {-170, -190, -29, -190, -120, -360};
  const double hi[6] = {170, 45, 256, 190, 120, 360};
  const double v[6] = {328, 300, 375, 375, 375, 600};
  for (int j = 0; j < 6; ++j) {
    c.arm.q_min[j] = deg2rad(lo[j]);
    c.arm.q_max[j] = deg2rad(hi[j]);
    c.arm.qd_max[j] = deg2rad(v[j]);
  }
  for (int j = 0; j < 7; ++j) {
    kinematics::TreeJoint tj;
    tj.type = kinematics::JointType::Revolute;
    tj.q_index = static_cast<std::int16_t>(j);
    tj.lower = j < 6 ? c.arm.q_min[j] : deg2rad(-360);
    tj.upper = j < 6 ? c.arm.q_max[j] : deg2rad(360);
    tj.velocity_limit = j < 6 ? c.arm.qd_max[j] : deg2rad(90);
    (void)c.tree.joints.push_back(tj);
  }
  c.tree.dof = 7;
  c.table_q_index = 6;
  c.home = {0, deg2rad(-90), deg2rad(180), 0, deg2rad(90), 0, 0, 0};
  return c;
}

struct Params : ::testing::Test {
  cell::CellModel cell = synthetic_cell();
  config::ConfigErrorInfo error_of(const std::string& yaml) {
    auto r = load_controller_params_text(yaml, "p.yaml", cell);
    EXPECT_FALSE(r.ok()) << "accepted:\n" << yaml;
    return r.ok() ? config::ConfigErrorInfo{} : r.error();
  }
};

TEST_F(Params, EmptyFileGivesDefaultsAndHome) {
  auto r = load_controller_params_text("", "p.yaml", cell);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const auto& c = r->controller;
  EXPECT_EQ(c.cycle_ns, 16'000'000);
  EXPECT_EQ(c.dof, 7u);
  EXPECT_EQ(c.table_q_index, 6);
  EXPECT_NEAR(c.initial_q_rad[1], deg2rad(-90), 1e-12);  // SRDF home
  EXPECT_NEAR(c.qd_max_rad_s[0], deg2rad(328), 1e-12);   // cell limits
  EXPECT_NEAR(c.q_max_rad[6], deg2rad(360), 1e-12);
  EXPECT_EQ(c.heartbeat.nominal_period_ns, 32'000'000);
  EXPECT_EQ(r->link.publish_every_cycles, 2u);
  EXPECT_DOUBLE_EQ(c.jog_tool_speed_cap_m_s, 0.25);
  EXPECT_TRUE(c.native_obstacles.empty());
}

TEST_F(Params, ReadsEverySection) {
  const std::string y =
      "controller:\n"
      "  cycle_ms: 16\n"
      "  joint_speed_max_deg_s: [300, 300, 300, 300, 300, 500, 60]\n"
      "  joint_accel_max_deg_s2: [1000, 1000, 1000, 1000, 1000, 2000, 120]\n"
      "  linear_speed_max_mm_s: 800\n"
      "  jog_tool_speed_cap_mm_s: 200\n"
      "  initial_joints_deg: [0, -90, 180, 0, 45, 0, 30]\n"
      "  servo_bandwidth_hz: 8\n"
      "heartbeat:\n  late_ms: 80\n  lost_ms: 250\n  ramp_down_per_s: 5\n  echo_late_ms: 350\n  "
      "echo_lost_ms: 520\n"
      "noise:\n  enabled: true\n  seed: 42\n  amplitude_deg: 0.01\n"
      "native_obstacles:\n"
      "  - {name: cnc, kind: box, center_mm: [150, 875, 260], size_mm: [840, 590, 1720]}\n"
      "  - {name: table, kind: cylinder, center_mm: [420, 0, -600], radius_mm: 190, height_mm: "
      "840}\n"
      "  - {kind: sphere, center_mm: [0, 0, 1500], radius_mm: 100}\n"
      "  - {kind: frustum, center_mm: [0, -500, 0], radius_mm: 100, radius_top_mm: 50, height_mm: "
      "200}\n"
      "link:\n  publish_every_cycles: 1\n"
      "watchdog:\n  anything: goes\n"
      "planner: {}\n";
  auto r = load_controller_params_text(y, "p.yaml", cell);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const auto& c = r->controller;
  EXPECT_NEAR(c.qd_max_rad_s[6], deg2rad(60), 1e-12);
  EXPECT_NEAR(c.qdd_max_rad_s2[5], deg2rad(2000), 1e-9);
  EXPECT_DOUBLE_EQ(c.linear_speed_max_m_s, 0.8);
  EXPECT_DOUBLE_EQ(c.jog_tool_speed_cap_m_s, 0.2);
  EXPECT_NEAR(c.initial_q_rad[6], deg2rad(30), 1e-12);
  EXPECT_DOUBLE_EQ(r->servo_bandwidth_hz, 8.0);
  EXPECT_EQ(c.heartbeat.late_ns, 80'000'000);
  EXPECT_EQ(c.heartbeat.lost_ns, 250'000'000);
  EXPECT_EQ(c.heartbeat.echo_late_ns, 350'000'000);
  EXPECT_EQ(c.heartbeat.echo_lost_ns, 520'000'000);
  EXPECT_TRUE(c.noise.enabled);
  EXPECT_EQ(c.noise.seed, 42u);
  ASSERT_EQ(c.native_obstacles.size(), 4u);
  EXPECT_EQ(c.native_obstacles[0].kind, firmware::NativeObstacleKind::Box);
  EXPECT_NEAR(c.native_obstacles[0].half_extents_m[2], 0.86, 1e-12);
  EXPECT_EQ(c.native_obstacles[1].kind, firmware::NativeObstacleKind::Cylinder);
  EXPECT_NEAR(c.native_obstacles[1].height_m, 0.84, 1e-12);
  EXPECT_EQ(c.native_obstacles[3].kind, firmware::NativeObstacleKind::Frustum);
  EXPECT_NEAR(c.native_obstacles[3].radius_top_m, 0.05, 1e-12);
  EXPECT_EQ(r->obstacle_names[0], "cnc");
  EXPECT_EQ(r->link.publish_every_cycles, 1u);
}

TEST_F(Params, ErrorsNameKeyAndLine) {
  struct Case {
    std::string yaml;
    config::ConfigError code;
    std::string needle;  ///< file:line:col: key
  };
  const std::vector<Case> cases = {
      {"controller:\n  cycle_ms: 16\n  cycle_time: 3\n", config::ConfigError::UnknownKey,
       "p.yaml:3:3: controller.cycle_time"},
      {"controler:\n  cycle_ms: 16\n", config::ConfigError::UnknownKey, "p.yaml:1:1: controler"},
      {"controller:\n  cycle_ms: 0\n", config::ConfigError::OutOfRange,
       "p.yaml:2:3: controller.cycle_ms"},
      {"controller:\n  cycle_ms: fast\n", config::ConfigError::WrongType,
       "p.yaml:2:3: controller.cycle_ms"},
      {"controller:\n  jog_tool_speed_cap_mm_s: 300\n", config::ConfigError::OutOfRange,
       "controller.jog_tool_speed_cap_mm_s"},
      {"controller:\n  joint_speed_max_deg_s: [1, 2, 3]\n", config::ConfigError::OutOfRange,
       "p.yaml:2:3: controller.joint_speed_max_deg_s"},
      {"controller:\n  joint_speed_max_deg_s: [300, 300, 300, 300, 300, 700, 60]\n",
       config::ConfigError::OutOfRange, "controller.joint_speed_max_deg_s: joint 6"},
      {"controller:\n  initial_joints_deg: [0, -90, 300, 0, 0, 0, 0]\n",
       config::ConfigError::OutOfRange, "controller.initial_joints_deg: joint 3"},
      {"controller:\n  servo_bandwidth_hz: 0.01\n", config::ConfigError::OutOfRange,
       "controller.servo_bandwidth_hz"},
      {"heartbeat:\n  late_ms: 300\n  lost_ms: 200\n", config::ConfigError::InvalidValue,
       "p.yaml:3:3: heartbeat.lost_ms"},
      {"heartbeat:\n  period_ms: 32\n  late_ms: 20\n", config::ConfigError::InvalidValue,
       "heartbeat.late_ms"},
      {"heartbeat:\n  echo_late_ms: 50\n", config::ConfigError::InvalidValue,
       "p.yaml:2:3: heartbeat.echo_late_ms"},
      {"heartbeat:\n  echo_late_ms: 500\n  echo_lost_ms: 450\n", config::ConfigError::InvalidValue,
       "p.yaml:3:3: heartbeat.echo_lost_ms"},
      {"heartbeat:\n  enabled: perhaps\n", config::ConfigError::WrongType,
       "p.yaml:2:3: heartbeat.enabled"},
      {"noise:\n  frequency_hz: 40\n", config::ConfigError::OutOfRange, "noise.frequency_hz"},
      {"noise:\n  amplitude_deg: 5\n", config::ConfigError::OutOfRange,
       "p.yaml:2:3: noise.amplitude_deg"},
      {"native_obstacles:\n  - {kind: cone, center_mm: [0, 0, 0]}\n",
       config::ConfigError::InvalidValue, "native_obstacles[0].kind"},
      {"native_obstacles:\n  - {kind: box, center_mm: [0, 0, 0]}\n",
       config::ConfigError::MissingKey, "native_obstacles[0].size_mm"},
      {"native_obstacles:\n  - {kind: sphere, center_mm: [0, 0, 0], radius_mm: 5, height_mm: 3}\n",
       config::ConfigError::UnknownKey, "native_obstacles[0].height_mm"},
      {"native_obstacles:\n"
       "  - {kind: sphere, center_mm: [0, 0, 0], radius_mm: 5}\n"
       "  - {kind: sphere, center_mm: [0, 0, 0], radius_mm: 5}\n"
       "  - {kind: sphere, center_mm: [0, 0, 0], radius_mm: 5}\n"
       "  - {kind: sphere, center_mm: [0, 0, 0], radius_mm: 5}\n"
       "  - {kind: sphere, center_mm: [0, 0, 0], radius_mm: 5}\n",
       config::ConfigError::OutOfRange, "native_obstacles: 5 entries"},
      {"link:\n  publish_every_cycles: 0\n", config::ConfigError::OutOfRange,
       "link.publish_every_cycles"},
      {"link:\n  publish_every: 2\n", config::ConfigError::UnknownKey,
       "p.yaml:2:3: link.publish_every"},
      {"controller: [1, 2]\n", config::ConfigError::WrongType, "controller"},
      {"controller:\n  cycle_ms: 16\n  cycle_ms: 8\n", config::ConfigError::DuplicateKey,
       "p.yaml:3:3"},
  };
  for (const auto& c : cases) {
    const auto e = error_of(c.yaml);
    EXPECT_EQ(e.code, c.code) << c.yaml << " -> " << e.message;
    EXPECT_NE(e.message.find(c.needle), std::string::npos) << c.yaml << " -> " << e.message;
  }
}

TEST_F(Params, SyntaxErrorAndMissingFile) {
  auto e = error_of("controller:\n  cycle_ms: [16\n");
  EXPECT_EQ(e.code, config::ConfigError::Syntax);
  EXPECT_NE(e.message.find("p.yaml:"), std::string::npos);
  auto f = load_controller_params("/nonexistent/params.yaml", cell);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().code, config::ConfigError::FileNotFound);
}

TEST_F(Params, LinkSectionHoldsOnlyThePublishRate) {
  auto r = load_controller_params_text("link:\n  publish_every_cycles: 3\n", "p.yaml", cell);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->link.publish_every_cycles, 3u);
  const auto e = error_of("link:\n  publish_every_cycles: 2\n  domain: 7\n");
  EXPECT_EQ(e.code, config::ConfigError::UnknownKey) << e.message;
  EXPECT_NE(e.message.find("domain"), std::string::npos) << e.message;
}

TEST(ReferenceParams, ParseAgainstTheReferenceCell) {
  const auto dir = cell::reference_cell_dir();
  auto c = cell::load_cell(dir);
  ASSERT_TRUE(c.ok()) << c.error().message;
  auto r = load_controller_params(default_params_file(dir), c.value());
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->controller.cycle_ns, 16'000'000);
  EXPECT_EQ(r->controller.heartbeat.nominal_period_ns, 32'000'000);
  EXPECT_EQ(r->link.publish_every_cycles, 2u);
  EXPECT_GE(r->controller.native_obstacles.size(), 1u);
  EXPECT_LE(r->controller.native_obstacles.size(), kMaxNativeObstacles);
}

}  // namespace
}  // namespace vigil::params
