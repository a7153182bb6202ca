// The RobotState fields of the next-move look-ahead (heartbeat target, slewed monitor speed,
// stopping flag, next move, delay before it): exact round trip, rejection of malformed samples.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vigil/wire/codec.hpp"

using namespace vigil;
using namespace vigil::wire;

namespace {

RobotState state_with_next() {
  RobotState s;
  s.seq = 17;
  s.dof = 7;
  s.mode = Mode::Auto;
  s.heartbeat_scale = 0.6;
  s.heartbeat_target = 0.375;
  s.monitor_speed_slewed_pct = 42.125;
  s.motion.spec.type = MoveType::Joint;
  s.motion.spec.id = 3;
  s.motion.stopping = true;
  Move& n = s.motion.next;
  n.type = MoveType::Linear;
  n.cartesian_target = true;
  for (std::size_t i = 0; i < 8; ++i) n.q_target_rad[i] = 0.01 * static_cast<double>(i + 1);
  n.p_target_m = {0.42, -0.03, 0.05};
  n.quat_target_wxyz = {0.0, 0.0, 1.0, 0.0};
  n.table_target_rad = -0.7;
  n.speed_pct = 35.0;
  n.accel_pct = 80.0;
  n.decel_pct = 65.0;
  n.delay_s = 0.0;
  n.id = 0xABCD1234u;
  s.motion.next_delay_s = 1.234;
  return s;
}

}  // namespace

TEST(CodecNext, NextMoveAndNewFieldsRoundTripExactly) {
  const RobotState s = state_with_next();
  vigil_wire_RobotState c{};
  encode(s, c);
  RobotState b;
  ASSERT_TRUE(decode(c, b));
  EXPECT_EQ(b.heartbeat_target, 0.375);
  EXPECT_EQ(b.monitor_speed_slewed_pct, 42.125);
  EXPECT_TRUE(b.motion.stopping);
  EXPECT_EQ(b.motion.next_delay_s, 1.234);
  const Move& n = b.motion.next;
  EXPECT_EQ(n.type, MoveType::Linear);
  EXPECT_TRUE(n.cartesian_target);
  EXPECT_EQ(n.q_target_rad, s.motion.next.q_target_rad);
  EXPECT_EQ(n.p_target_m, s.motion.next.p_target_m);
  EXPECT_EQ(n.quat_target_wxyz, s.motion.next.quat_target_wxyz);
  EXPECT_EQ(n.table_target_rad, -0.7);
  EXPECT_EQ(n.speed_pct, 35.0);
  EXPECT_EQ(n.accel_pct, 80.0);
  EXPECT_EQ(n.decel_pct, 65.0);
  EXPECT_EQ(n.id, 0xABCD1234u);
  // The current move is kept apart from the next one.
  EXPECT_EQ(b.motion.spec.type, MoveType::Joint);
  EXPECT_EQ(b.motion.spec.id, 3u);

  // The defaults round trip too: no next move, not stopping, flags false.
  RobotState d;
  d.dof = 7;
  d.heartbeat_target = 0.0;
  encode(d, c);
  RobotState db = s;
  ASSERT_TRUE(decode(c, db));
  EXPECT_EQ(db.motion.next.type, MoveType::None);
  EXPECT_FALSE(db.motion.stopping);
  EXPECT_EQ(db.motion.next_delay_s, 0.0);
  EXPECT_EQ(db.heartbeat_target, 0.0);
  EXPECT_EQ(db.monitor_speed_slewed_pct, 100.0);

  // Every wire move type is accepted in the next move (Delay is representable; None is "none").
  for (std::uint8_t t = 0; t <= 3; ++t) {
    encode(s, c);
    c.motion_next.type = t;
    RobotState tb;
    ASSERT_TRUE(decode(c, tb)) << int{t};
    EXPECT_EQ(static_cast<int>(tb.motion.next.type), int{t});
  }
}

TEST(CodecNext, MalformedNextMoveFieldsAreRejected) {
  const RobotState s = state_with_next();
  vigil_wire_RobotState c{};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* what;
    void (*spoil)(vigil_wire_RobotState&, double, double);
  };
  const Case cases[] = {
      {"next_delay NaN",
       [](vigil_wire_RobotState& x, double n, double) { x.motion_next_delay_s = n; }},
      {"next_delay +inf",
       [](vigil_wire_RobotState& x, double, double i) { x.motion_next_delay_s = i; }},
      {"next_delay -inf",
       [](vigil_wire_RobotState& x, double, double i) { x.motion_next_delay_s = -i; }},
      {"next_delay negative",
       [](vigil_wire_RobotState& x, double, double) { x.motion_next_delay_s = -0.016; }},
      {"next_delay tiny negative",
       [](vigil_wire_RobotState& x, double, double) { x.motion_next_delay_s = -1e-300; }},
      {"heartbeat_target NaN",
       [](vigil_wire_RobotState& x, double n, double) { x.heartbeat_target = n; }},
      {"heartbeat_target inf",
       [](vigil_wire_RobotState& x, double, double i) { x.heartbeat_target = i; }},
      {"monitor_speed_slewed NaN",
       [](vigil_wire_RobotState& x, double n, double) { x.monitor_speed_slewed_pct = n; }},
      {"next type 4", [](vigil_wire_RobotState& x, double, double) { x.motion_next.type = 4; }},
      {"next type 255", [](vigil_wire_RobotState& x, double, double) { x.motion_next.type = 255; }},
      {"next q_target NaN",
       [](vigil_wire_RobotState& x, double n, double) { x.motion_next.q_target_rad[5] = n; }},
      {"next p_target inf",
       [](vigil_wire_RobotState& x, double, double i) { x.motion_next.p_target_m[2] = i; }},
      {"next quat NaN",
       [](vigil_wire_RobotState& x, double n, double) { x.motion_next.quat_target_wxyz[0] = n; }},
      {"next speed NaN",
       [](vigil_wire_RobotState& x, double n, double) { x.motion_next.speed_pct = n; }},
      {"next delay_s inf",
       [](vigil_wire_RobotState& x, double, double i) { x.motion_next.delay_s = i; }},
  };
  for (const Case& k : cases) {
    encode(s, c);
    RobotState probe;
    ASSERT_TRUE(decode(c, probe)) << "unspoilt sample must decode (" << k.what << ")";
    k.spoil(c, nan, inf);
    RobotState out;
    out.seq = 99;
    EXPECT_FALSE(decode(c, out)) << k.what;
    EXPECT_EQ(out.seq, 99u) << k.what << ": a rejected sample leaves the output untouched";
  }
  // Zero delay is valid (a move directly after the current one).
  encode(s, c);
  c.motion_next_delay_s = 0.0;
  RobotState z;
  EXPECT_TRUE(decode(c, z));
  EXPECT_EQ(z.motion.next_delay_s, 0.0);
  c.motion_next_delay_s = -0.0;
  EXPECT_TRUE(decode(c, z)) << "-0.0 is not negative";
}
