// C sample <-> C++ message conversions: round trips and rejection of malformed samples.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "vigil/wire/codec.hpp"

using namespace vigil;
using namespace vigil::wire;

namespace {
RobotState sample_state() {
  RobotState s;
  s.seq = 42;
  s.controller_time_ns = 123'456'789;
  s.publish_time_ns = 123'999'000;
  s.cycle = 7777;
  s.dof = 7;
  for (std::size_t i = 0; i < 8; ++i) {
    s.q_cmd_rad[i] = 0.1 * static_cast<double>(i);
    s.q_meas_rad[i] = -0.2 * static_cast<double>(i);
    s.qd_meas_rad_s[i] = 0.01 * static_cast<double>(i);
    s.motion.q_start_rad[i] = 1.0 + static_cast<double>(i);
    s.motion.q_dest_rad[i] = 2.0 + static_cast<double>(i);
  }
  s.tool_p_m = {0.4, -0.1, 0.3};
  s.tool_quat_wxyz = {0.5, 0.5, 0.5, 0.5};
  s.mode = Mode::Manual;
  s.estop_latched = true;
  s.moving = true;
  s.monitor_speed_cmd_pct = 80;
  s.monitor_speed_eff_pct = 55.5;
  s.heartbeat_scale = 0.7;
  s.heartbeat_age_ns = 150'000'000;
  s.supervision = Supervision::Late;
  s.degradations = 3;
  s.motion.spec.type = MoveType::Linear;
  s.motion.spec.cartesian_target = true;
  s.motion.spec.p_target_m = {0.1, 0.2, 0.3};
  s.motion.spec.speed_pct = 30;
  s.motion.spec.id = 12;
  s.motion.path_s = 0.25;
  s.motion.path_sd_per_s = 0.5;
  s.motion.queue_length = 4;
  s.stop_reason = StopReason::HeartbeatLost;
  s.fault_code = 2;
  s.instructions_done = 9;
  s.program_idle = false;
  s.beep_level = 6;
  s.message_code = 301;
  s.echo_heartbeat_seq = 40;
  s.echo_heartbeat_send_time_ns = 99;
  s.echo_hold_ns = 1234;
  return s;
}
}  // namespace

TEST(Codec, RobotStateRoundTripsExactly) {
  const RobotState s = sample_state();
  vigil_wire_RobotState c{};
  encode(s, c);
  RobotState back;
  ASSERT_TRUE(decode(c, back));
  EXPECT_EQ(std::memcmp(&s.q_meas_rad, &back.q_meas_rad, sizeof s.q_meas_rad), 0);
  EXPECT_EQ(back.seq, s.seq);
  EXPECT_EQ(back.cycle, s.cycle);
  EXPECT_EQ(back.mode, s.mode);
  EXPECT_EQ(back.supervision, s.supervision);
  EXPECT_EQ(back.stop_reason, s.stop_reason);
  EXPECT_EQ(back.motion.spec.type, s.motion.spec.type);
  EXPECT_EQ(back.motion.spec.p_target_m, s.motion.spec.p_target_m);
  EXPECT_EQ(back.motion.q_dest_rad, s.motion.q_dest_rad);
  EXPECT_EQ(back.motion.queue_length, 4u);
  EXPECT_DOUBLE_EQ(back.monitor_speed_eff_pct, 55.5);
  EXPECT_EQ(back.echo_hold_ns, 1234);
  EXPECT_EQ(back.message_code, 301);
}

TEST(Codec, MalformedStatesAreRejected) {
  const RobotState s = sample_state();
  vigil_wire_RobotState c{};
  RobotState out;
  encode(s, c);
  c.dof = 0;
  EXPECT_FALSE(decode(c, out));
  encode(s, c);
  c.dof = 9;
  EXPECT_FALSE(decode(c, out));
  encode(s, c);
  c.mode = 2;
  EXPECT_FALSE(decode(c, out));
  encode(s, c);
  c.supervision = 5;
  EXPECT_FALSE(decode(c, out));
  encode(s, c);
  c.stop_reason = 8;
  EXPECT_FALSE(decode(c, out));
  encode(s, c);
  c.q_meas_rad[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(decode(c, out));
  encode(s, c);
  c.motion_spec.type = 4;
  EXPECT_FALSE(decode(c, out));
  encode(s, c);
  c.monitor_speed_eff_pct = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(decode(c, out));
  EXPECT_EQ(out.seq, 0u) << "a rejected sample leaves the output untouched";
}

TEST(Codec, RequestsHeartbeatsMotionsAcksRoundTripAndRejectBadKinds) {
  Request r;
  r.kind = RequestKind::PendantFeedback;
  r.seq = 5;
  r.beep_level = 7;
  r.message_code = 12;
  vigil_wire_Request rc{};
  encode(r, rc);
  Request rb;
  ASSERT_TRUE(decode(rc, rb));
  EXPECT_EQ(rb.kind, RequestKind::PendantFeedback);
  EXPECT_EQ(rb.beep_level, 7);
  rc.kind = static_cast<std::uint8_t>(RequestKind::Heartbeat);
  EXPECT_FALSE(decode(rc, rb)) << "heartbeats have their own topic";
  rc.kind = static_cast<std::uint8_t>(RequestKind::Motion);
  EXPECT_FALSE(decode(rc, rb));

  Heartbeat h{9, 100, 8, 77, 5};
  vigil_wire_Heartbeat hc{};
  encode(h, hc);
  Heartbeat hb;
  ASSERT_TRUE(decode(hc, hb));
  EXPECT_EQ(hb.seq, 9u);
  EXPECT_EQ(hb.echo_state_time_ns, 77);
  hc.pc_hold_ns = -1;
  EXPECT_FALSE(decode(hc, hb));

  MotionInstruction mi;
  mi.seq = 3;
  mi.move.type = MoveType::Joint;
  mi.move.q_target_rad[2] = 1.25;
  vigil_wire_MotionInstruction mc{};
  encode(mi, mc);
  MotionInstruction mb;
  ASSERT_TRUE(decode(mc, mb));
  EXPECT_EQ(mb.move.q_target_rad[2], 1.25);
  mc.move.delay_s = std::nan("");
  EXPECT_FALSE(decode(mc, mb));

  Ack a{RequestKind::MonitorSpeed, 4, AckCode::RejectedManualMode, 10};
  vigil_wire_Ack ac{};
  encode(a, ac);
  Ack ab;
  ASSERT_TRUE(decode(ac, ab));
  EXPECT_EQ(ab.code, AckCode::RejectedManualMode);
  EXPECT_STREQ(to_string(ab.code), "rejected_manual_mode");
  ac.code = kAckCodeMax + 1;  // one past the last code (rejected_workspace)
  EXPECT_FALSE(decode(ac, ab));
}

TEST(Codec, HeartbeatDecisionRoundTripsAndIsValidated) {
  Heartbeat h;
  h.seq = 4;
  h.send_time_ns = 1000;
  h.last_state_seq = 30;
  h.estop_wanted = true;
  h.estop_request_seq = 2;
  h.monitor_speed_target_pct = 35.5;
  h.monitor_speed_request_seq = 7;
  h.beep_level = 6;
  h.message_code = 12;
  h.feedback_request_seq = 3;
  vigil_wire_Heartbeat c{};
  encode(h, c);
  Heartbeat b;
  ASSERT_TRUE(decode(c, b));
  EXPECT_TRUE(b.estop_wanted);
  EXPECT_EQ(b.estop_request_seq, 2u);
  EXPECT_EQ(b.monitor_speed_target_pct, 35.5);
  EXPECT_EQ(b.monitor_speed_request_seq, 7u);
  EXPECT_EQ(b.beep_level, 6);
  EXPECT_EQ(b.message_code, 12);
  EXPECT_EQ(b.feedback_request_seq, 3u);
  auto reason = [](vigil_wire_Heartbeat x) {
    Heartbeat out;
    return decode(x, out).reason;
  };
  vigil_wire_Heartbeat bad = c;
  bad.monitor_speed_target_pct = 100.5;
  EXPECT_EQ(reason(bad), RejectReason::OutOfRange);
  bad = c;
  bad.monitor_speed_target_pct = std::nan("");
  EXPECT_EQ(reason(bad), RejectReason::NonFinite);
  bad = c;
  bad.beep_level = 11;
  EXPECT_EQ(reason(bad), RejectReason::OutOfRange);
  bad = c;
  bad.estop_request_seq = 0;  // a wish must name the request that carried it
  EXPECT_EQ(reason(bad), RejectReason::OutOfRange);
  bad = c;
  const unsigned char two = 2;  // not a boolean (Cyclone refuses it before delivery; decode too)
  std::memcpy(&bad.estop_wanted, &two, 1);
  EXPECT_EQ(reason(bad), RejectReason::UnknownEnum);
  bad = c;
  bad.estop_wanted = false;
  bad.estop_request_seq = 0;
  EXPECT_EQ(reason(bad), RejectReason::None);
}

TEST(Codec, EchoAgeAndEchoSupervisionTravelInTheState) {
  RobotState s;
  s.echo_age_ns = 123'000'000;
  s.echo_supervision = Supervision::Late;
  vigil_wire_RobotState c{};
  encode(s, c);
  RobotState b;
  ASSERT_TRUE(decode(c, b));
  EXPECT_EQ(b.echo_age_ns, 123'000'000);
  EXPECT_EQ(b.echo_supervision, Supervision::Late);
  c.echo_supervision = 5;
  EXPECT_EQ(decode(c, b).reason, RejectReason::UnknownEnum);
  c.echo_supervision = 2;
  c.echo_age_ns = -1;
  EXPECT_EQ(decode(c, b).reason, RejectReason::TimeImplausible);
}

TEST(Codec, StopReasonNamesContainHeartbeat) {
  EXPECT_NE(std::string(to_string(StopReason::HeartbeatLost)).find("heartbeat"), std::string::npos);
  for (int k = 0; k <= 4; ++k) EXPECT_STRNE(to_string(static_cast<RequestKind>(k)), "invalid");
}

TEST(Codec, CellFingerprintAndLabelRoundTripAndALabelIsAlwaysTerminated) {
  RobotState s = sample_state();
  for (std::size_t i = 0; i < s.cell_fingerprint.size(); ++i)
    s.cell_fingerprint[i] = static_cast<std::uint8_t>(i * 7 + 1);
  const char* label = "/tmp/mycell";
  std::memcpy(s.cell_label.data(), label, std::strlen(label));
  vigil_wire_RobotState c{};
  encode(s, c);
  RobotState back;
  ASSERT_TRUE(decode(c, back));
  EXPECT_EQ(back.cell_fingerprint, s.cell_fingerprint);
  EXPECT_STREQ(back.cell_label.data(), label);
  // A sender that fills the whole label without a NUL: cut at the last character, never read past.
  std::memset(c.cell_label, 'x', sizeof c.cell_label);
  ASSERT_TRUE(decode(c, back));
  EXPECT_EQ(back.cell_label.back(), '\0');
  EXPECT_EQ(std::strlen(back.cell_label.data()), back.cell_label.size() - 1);
}

// Every reason decode() gives, provoked on a sample that decodes before it is spoilt.
TEST(Codec, EachRejectReasonIsNamedAndProvoked) {
  const RobotState s = sample_state();
  vigil_wire_RobotState c{};
  RobotState out;
  const auto reason = [&](auto spoil) {
    encode(s, c);
    spoil(c);
    return decode(c, out).reason;
  };
  encode(s, c);
  ASSERT_TRUE(decode(c, out));
  EXPECT_EQ(reason([](auto& x) { x.dof = 0; }), RejectReason::BadCount);
  EXPECT_EQ(reason([](auto& x) { x.mode = 7; }), RejectReason::UnknownEnum);
  EXPECT_EQ(reason([](auto& x) { x.q_cmd_rad[2] = std::nan(""); }), RejectReason::NonFinite);
  EXPECT_EQ(reason([](auto& x) { x.q_meas_rad[2] = 1e300; }), RejectReason::OutOfRange);
  EXPECT_EQ(reason([](auto& x) { x.tool_p_m[0] = 11.0; }), RejectReason::OutOfRange);
  EXPECT_EQ(reason([](auto& x) { x.monitor_speed_cmd_pct = 250.0; }), RejectReason::OutOfRange);
  EXPECT_EQ(reason([](auto& x) { x.heartbeat_scale = 1.5; }), RejectReason::OutOfRange);
  EXPECT_EQ(reason([](auto& x) { x.motion_spec.speed_pct = -1.0; }), RejectReason::OutOfRange);
  EXPECT_EQ(reason([](auto& x) { x.motion_queue_length = 1'000'000; }), RejectReason::OutOfRange);
  EXPECT_EQ(reason([](auto& x) { x.controller_time_ns = -5; }), RejectReason::TimeImplausible);
  EXPECT_EQ(reason([](auto& x) { x.echo_hold_ns = INT64_MIN; }), RejectReason::TimeImplausible);

  Heartbeat h{9, 100, 8, 77, 5};
  vigil_wire_Heartbeat hc{};
  Heartbeat hb;
  encode(h, hc);
  ASSERT_TRUE(decode(hc, hb));
  hc.send_time_ns = INT64_MIN + 1;
  EXPECT_EQ(decode(hc, hb).reason, RejectReason::TimeImplausible);
  encode(h, hc);
  hc.pc_hold_ns = INT64_MAX;
  EXPECT_EQ(decode(hc, hb).reason, RejectReason::TimeImplausible);

  Request r;
  r.kind = RequestKind::MonitorSpeed;
  r.monitor_speed_pct = 50.0;
  vigil_wire_Request rc{};
  Request rb;
  encode(r, rc);
  ASSERT_TRUE(decode(rc, rb));
  rc.monitor_speed_pct = 101.0;
  EXPECT_EQ(decode(rc, rb).reason, RejectReason::OutOfRange);
  encode(r, rc);
  rc.beep_level = 11;
  EXPECT_EQ(decode(rc, rb).reason, RejectReason::OutOfRange);
  encode(r, rc);
  rc.kind = 9;
  EXPECT_EQ(decode(rc, rb).reason, RejectReason::UnknownEnum);

  MotionInstruction mi;
  mi.move.type = MoveType::Linear;
  mi.move.cartesian_target = true;
  vigil_wire_MotionInstruction mc{};
  MotionInstruction mb;
  encode(mi, mc);
  ASSERT_TRUE(decode(mc, mb));
  mc.move.p_target_m[0] = 1e300;  // the 1e300 m target
  EXPECT_EQ(decode(mc, mb).reason, RejectReason::OutOfRange);
  encode(mi, mc);
  mc.move.delay_s = 1e9;
  EXPECT_EQ(decode(mc, mb).reason, RejectReason::OutOfRange);

  for (std::size_t i = 0; i < kRejectReasons; ++i) {
    EXPECT_STRNE(to_string(static_cast<RejectReason>(i)), "invalid") << i;
  }
  EXPECT_STREQ(to_string(static_cast<RejectReason>(kRejectReasons)), "invalid");
  for (std::uint8_t code = 0; code <= kAckCodeMax; ++code) {
    EXPECT_STRNE(to_string(static_cast<AckCode>(code)), "invalid") << int{code};
  }
}
