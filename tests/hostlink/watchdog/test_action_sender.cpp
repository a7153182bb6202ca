// ActionSender: the Monitor's wishes become requests once, and nothing is asked of a
// controller whose e-stop is latched (no beep, no speed), until the latch is reset.
#include <gtest/gtest.h>

#include <algorithm>

#include "vigil/watchdog/action_sender.hpp"

namespace vigil::watchdog {
namespace {

constexpr std::int64_t kMs = 1'000'000;

wire::RobotState state(bool latched, wire::Mode mode = wire::Mode::Auto) {
  wire::RobotState s{};
  s.mode = mode;
  s.estop_latched = latched;
  s.monitor_speed_cmd_pct = 100.0;
  return s;
}

Actions beep(std::uint8_t level) {
  Actions a;
  a.beep_level = level;
  a.message_code = level > 0 ? 1 : 0;
  return a;
}

TEST(ActionSender, FeedbackIsSentOnceWhenItChanges) {
  ActionSender s(16 * kMs);
  EXPECT_FALSE(s.plan(state(false), beep(0), 0).feedback);  // silent is what the pendant has
  EXPECT_TRUE(s.plan(state(false), beep(3), 32 * kMs).feedback);
  EXPECT_FALSE(s.plan(state(false), beep(3), 64 * kMs).feedback);
  EXPECT_TRUE(s.plan(state(false), beep(5), 96 * kMs).feedback);
  EXPECT_EQ(s.feedback_requests, 2u);
}

TEST(ActionSender, NoFeedbackNorSpeedWhileTheEStopIsLatched) {
  ActionSender s(16 * kMs);
  Actions stop = beep(10);
  stop.estop = true;
  stop.set_monitor_speed = true;
  stop.monitor_speed_pct = 0.0;
  const Requests first = s.plan(state(false), stop, 0);
  EXPECT_TRUE(first.estop);
  EXPECT_TRUE(first.feedback);
  EXPECT_TRUE(first.monitor_speed);
  const std::uint64_t fb = s.feedback_requests, sp = s.speed_requests, es = s.estop_requests;
  // Latched: the Monitor's beep falls and its speed target climbs back (what the issue saw: 30
  // speed requests up to 100 %); none of it is sent, nor the e-stop again.
  for (int k = 1; k <= 40; ++k) {
    Actions a = beep(static_cast<std::uint8_t>(k % 11));
    a.set_monitor_speed = true;
    a.monitor_speed_pct = std::min(100.0, 2.5 * k);
    a.estop = k < 10;
    const Requests r = s.plan(state(true), a, k * 32 * kMs);
    EXPECT_FALSE(r.feedback) << "sample " << k;
    EXPECT_FALSE(r.monitor_speed) << "sample " << k;
    EXPECT_FALSE(r.estop) << "sample " << k;
  }
  EXPECT_EQ(s.feedback_requests, fb);
  EXPECT_EQ(s.speed_requests, sp);
  EXPECT_EQ(s.estop_requests, es);
  // Reset by the operator: what is wanted now is sent on the next sample.
  Actions after = beep(2);
  after.set_monitor_speed = true;
  after.monitor_speed_pct = 100.0;
  const Requests r = s.plan(state(false), after, 2000 * kMs);
  EXPECT_TRUE(r.feedback);
  EXPECT_TRUE(r.monitor_speed);
  EXPECT_FALSE(r.estop);
}

TEST(ActionSender, EStopIsResentUntilLatchedAtMostEveryResendPeriod) {
  ActionSender s(16 * kMs);
  Actions a;
  a.estop = true;
  EXPECT_TRUE(s.plan(state(false), a, 0).estop);
  EXPECT_FALSE(s.plan(state(false), a, 10 * kMs).estop);
  EXPECT_TRUE(s.plan(state(false), a, 32 * kMs).estop);
  EXPECT_FALSE(s.plan(state(true), a, 64 * kMs).estop);
  EXPECT_EQ(s.estop_requests, 2u);
}

// The heartbeat's wish is the Monitor's, every sample, between request re-sends too; none once
// the controller shows the e-stop latched.
TEST(ActionSender, HeartbeatWishFollowsTheMonitorUntilLatched) {
  ActionSender s(16 * kMs);
  Actions a;
  a.estop = true;
  EXPECT_TRUE(s.plan(state(false), a, 0).estop_wanted);
  EXPECT_TRUE(s.plan(state(false), a, 10 * kMs).estop_wanted);
  EXPECT_FALSE(s.plan(state(true), a, 20 * kMs).estop_wanted);
  a.estop = false;
  EXPECT_FALSE(s.plan(state(false), a, 40 * kMs).estop_wanted);
}

TEST(ActionSender, SpeedOnlyInAutoAndOnlyWhenItDiffers) {
  ActionSender s(16 * kMs);
  Actions a;
  a.set_monitor_speed = true;
  a.monitor_speed_pct = 50.0;
  EXPECT_FALSE(s.plan(state(false, wire::Mode::Manual), a, 0).monitor_speed);
  EXPECT_TRUE(s.plan(state(false), a, 32 * kMs).monitor_speed);
  wire::RobotState at50 = state(false);
  at50.monitor_speed_cmd_pct = 50.0;
  EXPECT_FALSE(s.plan(at50, a, 64 * kMs).monitor_speed);
  // Not taken by the controller after 200 ms: re-sent.
  EXPECT_TRUE(s.plan(state(false), a, 300 * kMs).monitor_speed);
}

}  // namespace
}  // namespace vigil::watchdog
