// The diagnostics topic's codec (docs/link.md, "Diagnostics"): round trip, NaN for "not
// known", and every rejection reason its decoder can give.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "vigil/wire/codec.hpp"

using namespace vigil;
using namespace vigil::wire;

namespace {
Diagnostics sample() {
  Diagnostics d;
  d.state_seq = 77;
  d.cycle = 1234;
  d.publish_time_ns = 5'000'000;
  d.mode = Mode::Auto;
  d.dof = 7;
  d.path_count = 3;
  for (std::size_t i = 0; i < 3; ++i) {
    d.path_tool_m[i] = {0.4 + 0.01 * static_cast<double>(i), -0.1, 0.3};
    for (std::size_t j = 0; j < kMaxJoints; ++j)
      d.path_q_rad[i][j] = 0.1 * static_cast<double>(i + j);
  }
  d.horizon_s = 0.21;
  d.reaction_s = 0.09;
  d.queries = 40;
  d.worst.index = 12;
  std::snprintf(d.worst.name.data(), d.worst.name.size(), "%s", "probe/tip <-> table_top/plate");
  d.worst.now_m = 0.05;
  d.worst.predicted_m = 0.012;
  d.worst.d_low_m = 0.01;
  d.worst.d_high_m = 0.05;
  d.closest = d.worst;
  d.decision = DiagDecision::Slow;
  d.beep_level = 7;
  d.set_speed = true;
  d.speed_target_pct = 35.0;
  d.cause = 1;
  return d;
}
vigil_wire_Diagnostics encoded(const Diagnostics& d) {
  vigil_wire_Diagnostics c;
  encode(d, c);
  return c;
}
RejectReason reason(const vigil_wire_Diagnostics& c) {
  Diagnostics out;
  return decode(c, out).reason;
}
}  // namespace

TEST(CodecDiagnostics, RoundTripsExactly) {
  const Diagnostics d = sample();
  Diagnostics out;
  ASSERT_TRUE(decode(encoded(d), out));
  EXPECT_EQ(out.state_seq, 77u);
  EXPECT_EQ(out.cycle, 1234u);
  EXPECT_EQ(out.path_count, 3u);
  EXPECT_EQ(out.path_tool_m[2], d.path_tool_m[2]);
  EXPECT_EQ(out.path_q_rad[1], d.path_q_rad[1]);
  EXPECT_EQ(out.worst.index, 12);
  EXPECT_STREQ(out.worst.name.data(), "probe/tip <-> table_top/plate");
  EXPECT_EQ(out.worst.predicted_m, 0.012);
  EXPECT_EQ(out.decision, DiagDecision::Slow);
  EXPECT_EQ(out.speed_target_pct, 35.0);
  EXPECT_TRUE(out.set_speed);
}

TEST(CodecDiagnostics, InfinitiesLeaveAsNanAndNanIsAccepted) {
  Diagnostics d = sample();
  d.worst.predicted_m = std::numeric_limits<double>::infinity();  // no violation ahead
  d.horizon_s = std::numeric_limits<double>::infinity();
  const vigil_wire_Diagnostics c = encoded(d);
  EXPECT_TRUE(std::isnan(c.worst.predicted_m));
  EXPECT_TRUE(std::isnan(c.horizon_s));
  Diagnostics out;
  ASSERT_TRUE(decode(c, out));
  EXPECT_TRUE(std::isnan(out.worst.predicted_m));
}

TEST(CodecDiagnostics, PathPointsBeyondTheCountAreNotSent) {
  Diagnostics d = sample();
  d.path_tool_m[5] = {9.0, 9.0, 9.0};
  const vigil_wire_Diagnostics c = encoded(d);
  EXPECT_EQ(c.path_tool_m[15], 0.0);
}

TEST(CodecDiagnostics, EveryMalformedFieldIsRejectedWithItsReason) {
  const vigil_wire_Diagnostics good = encoded(sample());
  auto with = [&](auto change) {
    vigil_wire_Diagnostics c = good;
    change(c);
    return reason(c);
  };
  EXPECT_EQ(with([](auto& c) { c.dof = 0; }), RejectReason::BadCount);
  EXPECT_EQ(with([](auto& c) { c.dof = 9; }), RejectReason::BadCount);
  EXPECT_EQ(with([](auto& c) { c.path_count = 65; }), RejectReason::BadCount);
  EXPECT_EQ(with([](auto& c) { c.mode = 2; }), RejectReason::UnknownEnum);
  EXPECT_EQ(with([](auto& c) { c.decision = 4; }), RejectReason::UnknownEnum);
  EXPECT_EQ(with([](auto& c) { c.cause = 6; }), RejectReason::UnknownEnum);
  EXPECT_EQ(with([](auto& c) { c.beep_level = 11; }), RejectReason::OutOfRange);
  EXPECT_EQ(with([](auto& c) { c.speed_target_pct = 101.0; }), RejectReason::OutOfRange);
  EXPECT_EQ(with([](auto& c) { c.speed_target_pct = std::nan(""); }), RejectReason::NonFinite);
  EXPECT_EQ(with([](auto& c) { c.horizon_s = -1.0; }), RejectReason::OutOfRange);
  EXPECT_EQ(with([](auto& c) { c.horizon_s = std::numeric_limits<double>::infinity(); }),
            RejectReason::NonFinite);
  EXPECT_EQ(with([](auto& c) { c.publish_time_ns = -1; }), RejectReason::TimeImplausible);
  EXPECT_EQ(with([](auto& c) { c.path_tool_m[4] = 1e300; }), RejectReason::OutOfRange);
  EXPECT_EQ(with([](auto& c) { c.path_q_rad[3] = std::nan(""); }), RejectReason::NonFinite);
  EXPECT_EQ(with([](auto& c) { c.worst.index = -2; }), RejectReason::OutOfRange);
  EXPECT_EQ(with([](auto& c) { c.closest.index = static_cast<std::int16_t>(kMaxPairs); }),
            RejectReason::OutOfRange);
  EXPECT_EQ(with([](auto& c) { c.worst.now_m = 11.0; }), RejectReason::OutOfRange);
  EXPECT_EQ(with([](auto& c) { c.worst.d_low_m = -std::numeric_limits<double>::infinity(); }),
            RejectReason::NonFinite);
  // Points past the count are not looked at.
  EXPECT_EQ(with([](auto& c) { c.path_tool_m[3 * 10] = std::nan(""); }), RejectReason::None);
}

TEST(CodecDiagnostics, AnUnterminatedPairNameIsCut) {
  vigil_wire_Diagnostics c = encoded(sample());
  std::memset(c.worst.name, 'x', sizeof c.worst.name);
  Diagnostics out;
  ASSERT_TRUE(decode(c, out));
  EXPECT_EQ(std::strlen(out.worst.name.data()), kDiagPairChars - 1);
}

TEST(CodecDiagnostics, ARejectedSampleLeavesTheOutputUntouched) {
  vigil_wire_Diagnostics c = encoded(sample());
  c.cause = 99;
  Diagnostics out;
  out.state_seq = 5;
  EXPECT_FALSE(decode(c, out));
  EXPECT_EQ(out.state_seq, 5u);
}
