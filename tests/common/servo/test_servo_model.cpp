// The servo model: exact one-cycle lag, and a critically damped second order without overshoot.
#include <gtest/gtest.h>

#include "vigil/servo/servo_model.hpp"

namespace vigil::servo {
namespace {

TEST(ServoModel, OneCycleLag) {
  JointArray q0{};
  q0[2] = 1.0;
  ServoModel p(7, 0.016, 0.0, q0);
  EXPECT_DOUBLE_EQ(p.feedback().q_rad[2], 1.0);
  JointArray cmd = q0;
  cmd[2] = 1.1;
  p.advance(cmd);
  EXPECT_DOUBLE_EQ(p.feedback().q_rad[2], 1.1);
  EXPECT_NEAR(p.feedback().qd_rad_s[2], 0.1 / 0.016, 1e-9);
  p.advance(cmd);
  EXPECT_DOUBLE_EQ(p.feedback().qd_rad_s[2], 0.0);
}

TEST(ServoModel, CriticallyDampedServoConvergesWithoutOvershoot) {
  ServoModel p(7, 0.016, 5.0, JointArray{});
  JointArray cmd{};
  cmd[0] = 1.0;
  double prev = 0.0;
  for (int k = 0; k < 200; ++k) {
    p.advance(cmd);
    const double q = p.feedback().q_rad[0];
    EXPECT_LE(q, 1.0 + 1e-12);
    EXPECT_GE(q, prev - 1e-12);  // monotonic step response
    prev = q;
  }
  EXPECT_NEAR(prev, 1.0, 1e-9);
  // Compare with the analytic step response 1 - (1 + w t) e^(-w t) after 5 cycles.
  ServoModel a(7, 0.016, 5.0, JointArray{});
  for (int k = 0; k < 5; ++k) a.advance(cmd);
  const double w = 2 * kPi * 5.0, t = 5 * 0.016;
  EXPECT_NEAR(a.feedback().q_rad[0], 1.0 - (1.0 + w * t) * std::exp(-w * t), 1e-12);
}

TEST(ServoModel, UntouchedJointsBeyondDofStayPut) {
  ServoModel p(3, 0.016, 0.0, JointArray{});
  JointArray cmd{};
  cmd.fill(1.0);
  p.advance(cmd);
  EXPECT_DOUBLE_EQ(p.feedback().q_rad[2], 1.0);
  EXPECT_DOUBLE_EQ(p.feedback().q_rad[3], 0.0);
}

}  // namespace
}  // namespace vigil::servo
