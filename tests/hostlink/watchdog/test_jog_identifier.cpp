// Eq. 1 / eq. 2 identification on kinematically generated jogs of every mode, with noise.
#include <gtest/gtest.h>

#include "jog_traces.hpp"

namespace vigil::watchdog {
namespace {

using testing::EvalRow;
using testing::TraceMode;
using testing::TraceOptions;

kinematics::ArmKinematics arm() {
  kinematics::ArmKinematics a;
  a.T_flange_tool.translation() = Vec3(0.0, 0.05, 0.12);  // an offset probe, like the cell's
  return a;
}

JointArray start_q(int k) {
  static const JointArray qs[] = {
      {0.3, -0.9, 2.4, 0.4, 0.9, 0.2, 0.0, 0.0},
      {-0.6, -1.2, 2.0, -0.5, 1.2, -0.4, 0.3, 0.0},
      {1.0, -0.7, 2.6, 1.0, -0.8, 0.6, -0.5, 0.0},
  };
  return qs[k % 3];
}

TEST(JogTravel, AcceleratesToCapAndBrakesWithoutReversing) {
  EXPECT_DOUBLE_EQ(jog_travel(0.1, 0.0, 1.0, 2.0), 0.2);
  EXPECT_NEAR(jog_travel(0.0, 1.0, 0.5, 0.25), 0.5 * 0.0625, 1e-12);
  // capped: 0.5 s to reach 0.5 (0.125 m), then 0.5 m/s for 0.5 s
  EXPECT_NEAR(jog_travel(0.0, 1.0, 0.5, 1.0), 0.125 + 0.25, 1e-12);
  // braking from 0.2 at 1: stops after 0.2 s at 0.02 m, whatever the horizon
  EXPECT_NEAR(jog_travel(0.2, -1.0, 1.0, 5.0), 0.02, 1e-12);
  EXPECT_EQ(jog_travel(0.2, 0.0, 1.0, -1.0), 0.0);
  EXPECT_EQ(jog_travel(std::nan(""), 0.0, 1.0, 1.0), 0.0);
}

TEST(JogIdentifier, UnknownUntilEnoughSamples) {
  JogIdentifier id;
  const auto a = arm();
  EXPECT_EQ(id.identify(a.jacobian(ArmJoints{})).model, JogModel::Unknown);
}

TEST(JogIdentifier, NoiseFreeJointJogIsJointWithItsSpeed) {
  const auto a = arm();
  TraceOptions o;
  o.noise_rad = 0.0;
  const auto tr = testing::make_trace(a, start_q(0), TraceMode::Joint, 1, +1, o);
  JogIdentifier id;
  JogEstimate e;
  for (std::size_t k = 0; k < 40; ++k) id.push(tr.measured[k]);
  const JointArray& q = tr.measured[39].q_rad;
  e = id.identify(a.jacobian(ArmJoints{q[0], q[1], q[2], q[3], q[4], q[5]}));
  ASSERT_EQ(e.model, JogModel::Joint);
  EXPECT_LT(e.loss_joint_m, 1e-6);
  EXPECT_GT(e.loss_cart_m, 10 * e.loss_joint_m);
  // The direction is joint 2 only.
  for (std::size_t j = 0; j < 7; ++j) {
    if (j != 1) {
      EXPECT_NEAR(e.dq_dsigma[j], 0.0, 1e-6) << j;
    }
  }
  // Joint speed = sigma speed * dq/dsigma: 0.6 * 25 % of 300 deg/s.
  EXPECT_NEAR(e.speed_m_s * e.dq_dsigma[1], 0.6 * 0.25 * a.qd_max[1], 1e-3);
}

TEST(JogIdentifier, NoiseFreeWorldTranslationIsCartesianAlongTheAxis) {
  const auto a = arm();
  TraceOptions o;
  o.noise_rad = 0.0;
  const auto tr = testing::make_trace(a, start_q(1), TraceMode::WorldTranslate, 2, -1, o);
  ASSERT_GT(tr.measured.size(), 30u);
  JogIdentifier id;
  for (std::size_t k = 0; k < 30; ++k) id.push(tr.measured[k]);
  const JointArray& q = tr.measured[29].q_rad;
  const JogEstimate e = id.identify(a.jacobian(ArmJoints{q[0], q[1], q[2], q[3], q[4], q[5]}));
  ASSERT_EQ(e.model, JogModel::Cartesian);
  EXPECT_LT(e.loss_cart_m, 1e-6);
  EXPECT_NEAR(e.dp_dsigma.z(), -1.0, 1e-6);
  EXPECT_NEAR(e.speed_m_s, 0.6 * 0.25, 1e-4);
}

TEST(JogIdentifier, NoiseFreeToolRotationKeepsItsAxis) {
  const auto a = arm();
  TraceOptions o;
  o.noise_rad = 0.0;
  const auto tr = testing::make_trace(a, start_q(0), TraceMode::ToolRotate, 3, +1, o);
  ASSERT_GT(tr.measured.size(), 20u);
  JogIdentifier id;
  for (std::size_t k = 0; k < 20; ++k) id.push(tr.measured[k]);
  const JointArray& q = tr.measured[19].q_rad;
  const JogEstimate e = id.identify(a.jacobian(ArmJoints{q[0], q[1], q[2], q[3], q[4], q[5]}));
  ASSERT_EQ(e.model, JogModel::Cartesian);
  const Iso3 T0 = a.tool_pose(ArmJoints{start_q(0)[0], start_q(0)[1], start_q(0)[2], start_q(0)[3],
                                        start_q(0)[4], start_q(0)[5]});
  const Vec3 want = T0.rotation().col(0);
  EXPECT_GT(std::abs(e.axis.dot(want)), 1.0 - 1e-6);
  EXPECT_LT(e.dp_dsigma.norm(), 1e-6);
  // sigma = 0.1 m per rad: angular speed 0.3 rad/s.
  EXPECT_NEAR(e.speed_m_s * e.dtheta_dsigma, 0.3, 1e-3);
}

TEST(JogIdentifier, VibrationAtStandstillIsStandstill) {
  const auto a = arm();
  TraceOptions o;
  o.noise_rad = 3e-4;
  o.speed_frac = 0.0;
  const auto tr = testing::make_trace(a, start_q(2), TraceMode::Joint, 0, +1, o);
  JogIdentifier id;
  int still = 0, decided = 0;
  for (const auto& s : tr.measured) {
    id.push(s);
    if (id.size() < id.config().window) continue;
    ++decided;
    const JointArray& q = s.q_rad;
    if (id.identify(a.jacobian(ArmJoints{q[0], q[1], q[2], q[3], q[4], q[5]})).model ==
        JogModel::Standstill)
      ++still;
  }
  ASSERT_GT(decided, 20);
  EXPECT_EQ(still, decided);
}

TEST(JogIdentifier, OlderSampleResetsTheWindow) {
  JogIdentifier id;
  JogSample s;
  for (int k = 0; k < 8; ++k) {
    s.time_ns = k * 32'000'000;
    id.push(s);
  }
  EXPECT_EQ(id.size(), 8u);
  s.time_ns = 0;
  id.push(s);
  EXPECT_EQ(id.size(), 1u);
}

// The figures of docs/reports/jog-identification.md (jog_eval prints the full table): every
// jog mode and axis, three start poses, vibration noise on. Model choice >= 95 % correct on
// moving samples, TCP error at a 0.32 s horizon p95 below 5 mm.
TEST(JogIdentifier, NoisyJogsOfEveryModeAreIdentified) {
  const auto a = arm();
  const JogFitConfig cfg;
  EvalRow all;
  std::uint64_t seed = 1;
  for (int pose = 0; pose < 3; ++pose) {
    for (auto mode : {TraceMode::Joint, TraceMode::WorldTranslate, TraceMode::WorldRotate,
                      TraceMode::ToolTranslate, TraceMode::ToolRotate}) {
      const int axes = mode == TraceMode::Joint ? 6 : 3;
      for (int axis = 0; axis < axes; ++axis) {
        TraceOptions o;
        o.seed = ++seed;
        o.duration_s = 1.2;
        const int ax =
            mode == TraceMode::WorldRotate || mode == TraceMode::ToolRotate ? axis + 3 : axis;
        const auto tr =
            testing::make_trace(a, start_q(pose), mode, ax, (pose + axis) % 2 ? -1 : +1, o);
        testing::evaluate(a, tr, cfg, 0.32, all);
      }
    }
  }
  ASSERT_GT(all.decisions, 500u);
  const double acc = static_cast<double>(all.correct) / static_cast<double>(all.decisions);
  EXPECT_GE(acc, 0.95) << all.correct << "/" << all.decisions << " standstill " << all.standstill;
  EXPECT_LT(testing::percentile(all.err_mm, 0.95), 5.0);
}

}  // namespace
}  // namespace vigil::watchdog
