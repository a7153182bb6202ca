// MANUAL jog: joint, world and tool modes, pendant speed, the 250 mm/s cap, accel-limited
// start/stop, joint limits.
#include <gtest/gtest.h>

#include "rig.hpp"

namespace vigil::firmware::test {
namespace {

struct JogRig : Rig {
  JogRig() { in.pendant.mode_switch = Mode::Manual; }
  void press(JogMode mode, std::uint8_t axis, std::int8_t dir, Scalar pct) {
    in.pendant.jog_mode = mode;
    in.pendant.jog_axis = axis;
    in.pendant.jog_direction = dir;
    in.pendant.jog_speed_pct = pct;
  }
  void release() { in.pendant.jog_direction = 0; }
};

Scalar tcp_speed(const JointArray& a, const JointArray& b) {
  const ControllerConfig c = reference_config();
  return (tool(c, a).translation() - tool(c, b).translation()).norm() / kDt;
}

TEST(Jog, JointModeMovesOneJointAtPendantSpeedWithAccelLimits) {
  JogRig rig;
  const ControllerConfig cfg = reference_config();
  rig.press(JogMode::Joint, 5, 1, 40.0);  // J6: no TCP-cap effect (the probe is on its axis)
  Scalar prev_v = 0.0;
  const Scalar acc = cfg.jog_accel_pct / 100.0 * cfg.qdd_max_rad_s2[5];
  for (int i = 0; i < 60; ++i) {
    const StepOutput& o = rig.step();
    for (std::size_t j = 0; j < 7; ++j) {
      if (j != 5) {
        EXPECT_EQ(o.q_cmd_rad[j], home_q()[j]);
      }
    }
    EXPECT_LE(o.qd_cmd_rad_s[5] - prev_v, acc * kDt * (1 + 1e-9));
    prev_v = o.qd_cmd_rad_s[5];
  }
  EXPECT_EQ(rig.out->jog_mode, JogMode::Joint);
  EXPECT_NEAR(rig.out->qd_cmd_rad_s[5],
              0.4 * cfg.jog_joint_speed_pct_max / 100.0 * cfg.qd_max_rad_s[5], 1e-9);
  rig.release();
  int n = 0;
  while (rig.out->moving && n < 100) {
    rig.step();
    EXPECT_LE(prev_v - rig.out->qd_cmd_rad_s[5], acc * kDt * (1 + 1e-9));
    prev_v = rig.out->qd_cmd_rad_s[5];
    ++n;
  }
  EXPECT_GT(n, 2);  // a ramp, not a step
  EXPECT_FALSE(rig.out->moving);
}

TEST(Jog, JointJogTcpSpeedCapped) {
  JogRig rig;
  rig.press(JogMode::Joint, 0, 1,
            100.0);  // J1 at 25 % of 328 deg/s would move the probe > 250 mm/s
  Scalar peak = 0.0;
  JointArray prev = home_q();
  for (int i = 0; i < 100; ++i) {
    const StepOutput& o = rig.step();
    peak = std::max(peak, tcp_speed(o.q_cmd_rad, prev));
    prev = o.q_cmd_rad;
  }
  EXPECT_LE(peak, 0.25 * (1 + 1e-3));
  EXPECT_GT(peak, 0.2);
}

TEST(Jog, WorldTranslationAlongOneAxisAtCappedSpeed) {
  JogRig rig;
  const ControllerConfig cfg = reference_config();
  const Iso3 T0 = tool(cfg, home_q());
  rig.press(JogMode::World, 1, -1, 100.0);  // -Y
  JointArray prev = home_q();
  Scalar peak = 0.0;
  for (int i = 0; i < 40; ++i) {
    const StepOutput& o = rig.step();
    const Iso3 T = tool(cfg, o.q_cmd_rad);
    const Vec3 d = T.translation() - T0.translation();
    EXPECT_LT(std::hypot(d.x(), d.z()), 1e-8);
    EXPECT_LE(d.y(), 1e-12);
    EXPECT_LT(Eigen::AngleAxis<Scalar>(T.rotation() * T0.rotation().transpose()).angle(), 1e-8);
    peak = std::max(peak, tcp_speed(o.q_cmd_rad, prev));
    prev = o.q_cmd_rad;
  }
  EXPECT_NEAR(peak, cfg.jog_tool_speed_cap_m_s, 1e-6);
  EXPECT_EQ(rig.out->q_cmd_rad[6], home_q()[6]);
}

TEST(Jog, WorldRotationKeepsTheTcpAndTurnsAboutTheAxis) {
  JogRig rig;
  const ControllerConfig cfg = reference_config();
  const Iso3 T0 = tool(cfg, home_q());
  rig.press(JogMode::World, 5, 1, 50.0);  // +Rz
  rig.run(30);
  const Iso3 T = tool(cfg, rig.out->q_cmd_rad);
  EXPECT_LT((T.translation() - T0.translation()).norm(), 1e-8);
  const Eigen::AngleAxis<Scalar> rel(T.rotation() * T0.rotation().transpose());
  EXPECT_GT(rel.angle(), 0.05);
  EXPECT_GT(rel.axis().dot(Vec3::UnitZ()), 1.0 - 1e-8);
}

TEST(Jog, ToolModeTranslatesAlongTheToolAxis) {
  JogRig rig;
  const ControllerConfig cfg = reference_config();
  const Iso3 T0 = tool(cfg, home_q());
  const Vec3 z_tool = T0.rotation().col(2);
  rig.press(JogMode::Tool, 2, 1, 30.0);
  rig.run(30);
  const Vec3 d = tool(cfg, rig.out->q_cmd_rad).translation() - T0.translation();
  EXPECT_GT(d.norm(), 0.01);
  EXPECT_GT(d.normalized().dot(z_tool), 1.0 - 1e-9);
  EXPECT_NEAR(rig.out->qd_cmd_rad_s[6], 0.0, 0.0);
}

TEST(Jog, StopsExactlyAtAJointLimitWithoutAFault) {
  JogRig rig;
  const ControllerConfig cfg = reference_config();
  rig.press(JogMode::Joint, 4, 1, 100.0);  // J5 towards +120 deg
  Scalar prev_v = 0.0;
  const Scalar stop = cfg.jog_accel_pct / 100.0 * cfg.qdd_max_rad_s2[4];
  for (int i = 0; i < 400; ++i) {
    const StepOutput& o = rig.step();
    EXPECT_LE(o.q_cmd_rad[4], cfg.q_max_rad[4]);
    EXPECT_LE(prev_v - o.qd_cmd_rad_s[4], stop * kDt * (1 + 1e-6) + 1e-12);
    prev_v = o.qd_cmd_rad_s[4];
  }
  EXPECT_EQ(rig.out->q_cmd_rad[4], cfg.q_max_rad[4]);
  EXPECT_EQ(rig.out->stop_reason, StopReason::None);
  EXPECT_TRUE(rig.out->jog_blocked);
  EXPECT_FALSE(rig.out->moving);
  // The other direction is free.
  rig.release();
  rig.step();
  EXPECT_FALSE(rig.out->jog_blocked);
  rig.press(JogMode::Joint, 4, -1, 100.0);
  rig.run(10);
  EXPECT_LT(rig.out->q_cmd_rad[4], cfg.q_max_rad[4]);
}

TEST(Jog, CartesianJogStopsBeforeAJointLimit) {
  JogRig rig;
  const ControllerConfig cfg = reference_config();
  rig.press(JogMode::World, 2, -1, 100.0);  // straight down until something runs out
  for (int i = 0; i < 1500 && !rig.out->jog_blocked; ++i) {
    rig.step();
    for (std::size_t j = 0; j < 7; ++j) {
      ASSERT_LE(rig.out->q_cmd_rad[j], cfg.q_max_rad[j]);
      ASSERT_GE(rig.out->q_cmd_rad[j], cfg.q_min_rad[j]);
    }
  }
  rig.run(5);
  EXPECT_FALSE(rig.out->moving);
  EXPECT_EQ(rig.out->stop_reason, StopReason::None);
}

TEST(Jog, IgnoredInAutoAndStoppedByModeSwitch) {
  JogRig rig;
  rig.in.pendant.mode_switch = Mode::Auto;
  rig.press(JogMode::Joint, 5, 1, 100.0);
  rig.run(20);
  EXPECT_FALSE(rig.out->moving);
  rig.in.pendant.mode_switch = Mode::Manual;
  rig.run(30);
  EXPECT_TRUE(rig.out->moving);
  rig.in.pendant.mode_switch = Mode::Auto;  // key still held
  Scalar prev = rig.out->qd_cmd_rad_s[5];
  const ControllerConfig cfg = reference_config();
  const Scalar stop = cfg.estop_decel_pct / 100.0 * cfg.qdd_max_rad_s2[5];
  rig.run_until(
      [&](const StepOutput& o) {
        EXPECT_LE(prev - o.qd_cmd_rad_s[5], stop * kDt * (1 + 1e-9));
        prev = o.qd_cmd_rad_s[5];
        return !o.moving;
      },
      100);
  EXPECT_FALSE(rig.out->moving);
  EXPECT_EQ(rig.out->mode, Mode::Auto);
}

TEST(Jog, EstopStopsAJog) {
  JogRig rig;
  rig.press(JogMode::World, 0, 1, 100.0);
  rig.run(20);
  ASSERT_TRUE(rig.out->moving);
  rig.in.pendant.estop_pressed = true;
  rig.run(30);
  EXPECT_FALSE(rig.out->moving);
  EXPECT_EQ(rig.out->stop_reason, StopReason::EStopPendant);
}

}  // namespace
}  // namespace vigil::firmware::test
