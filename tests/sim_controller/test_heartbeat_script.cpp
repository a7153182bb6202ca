// Scripted heartbeats: period, gaps, delays, stop; errors with file:line.
#include <gtest/gtest.h>

#include "vigil/sim/heartbeat_script.hpp"

namespace vigil::sim {
namespace {

constexpr std::int64_t kMs = 1'000'000;
using Inbox = FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle>;

HeartbeatScript ok(const std::string& t) {
  auto r = parse_heartbeat_script_text(t, "h.hb");
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() ? std::move(r).value() : HeartbeatScript{};
}

/// Runs the link over 16 ms cycles; returns (cycle time, seq, send time) of deliveries.
struct Delivery {
  std::int64_t at_ns, send_ns;
  std::uint32_t seq;
};
std::vector<Delivery> run(const HeartbeatScript& s, std::int64_t until_ns) {
  ScriptedHeartbeatLink link(s, 2);
  std::vector<Delivery> out;
  firmware::StepOutput o;
  for (std::int64_t t = 0; t <= until_ns; t += 16 * kMs) {
    Inbox in;
    link.poll(t, in);
    for (const auto& m : in) {
      EXPECT_EQ(m.kind, firmware::HostMessageKind::Heartbeat);
      out.push_back({t, m.send_time_ns, m.seq});
    }
    link.publish(t, o);
  }
  return out;
}

TEST(HeartbeatScript, PeriodicBeats) {
  const auto d = run(ok("period 32\n"), 320 * kMs);
  ASSERT_EQ(d.size(), 11u);  // 0, 32, ..., 320
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_EQ(d[i].seq, i + 1);
    EXPECT_EQ(d[i].send_ns, static_cast<std::int64_t>(i) * 32 * kMs);
    EXPECT_EQ(d[i].at_ns, d[i].send_ns);
  }
}

TEST(HeartbeatScript, GapSendsNothingInside) {
  const auto d = run(ok("period 32\ngap 0.1 0.2\n"), 640 * kMs);
  for (const auto& x : d) {
    EXPECT_FALSE(x.send_ns >= 100 * kMs && x.send_ns < 300 * kMs) << x.send_ns;
  }
  // Sequence numbers stay contiguous: a gap is the watchdog not sending, not loss.
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_EQ(d[i].seq, i + 1);
  }
}

TEST(HeartbeatScript, DelayDeliversLaterInOrder) {
  const auto d = run(ok("delay 0.064 0.064 100\n"), 640 * kMs);
  bool saw_delayed = false;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d[i].send_ns >= 64 * kMs && d[i].send_ns < 128 * kMs) {
      EXPECT_GE(d[i].at_ns, d[i].send_ns + 100 * kMs);
      saw_delayed = true;
    } else {
      EXPECT_EQ(d[i].at_ns, d[i].send_ns);
    }
    if (i > 0) {
      EXPECT_GE(d[i].at_ns, d[i - 1].at_ns);
    }
  }
  EXPECT_TRUE(saw_delayed);
}

TEST(HeartbeatScript, StartAndStop) {
  const auto d = run(ok("start 0.1\nstop 0.2\n"), 640 * kMs);
  ASSERT_FALSE(d.empty());
  EXPECT_GE(d.front().send_ns, 100 * kMs);
  EXPECT_LT(d.back().send_ns, 200 * kMs);
}

TEST(HeartbeatScript, LastStateSeqFollowsPublishes) {
  ScriptedHeartbeatLink link(ok("period 32\n"), 2);
  firmware::StepOutput o;
  std::uint32_t last = 0;
  for (int k = 0; k < 40; ++k) {
    Inbox in;
    link.poll(k * 16 * kMs, in);
    for (const auto& m : in) {
      EXPECT_GE(m.last_state_seq, last);
      last = m.last_state_seq;
    }
    link.publish(k * 16 * kMs, o);
  }
  EXPECT_GE(last, 18u);
}

TEST(HeartbeatScript, Errors) {
  struct Case {
    std::string text;
    HeartbeatScriptError code;
    std::string where;
  };
  const std::vector<Case> cases = {
      {"period 32\nbeat 3\n", HeartbeatScriptError::Syntax, "h.hb:2:"},
      {"period 0\n", HeartbeatScriptError::OutOfRange, "h.hb:1:"},
      {"period x\n", HeartbeatScriptError::Syntax, "h.hb:1:"},
      {"gap 1\n", HeartbeatScriptError::Syntax, "h.hb:1:"},
      {"gap 1 -2\n", HeartbeatScriptError::OutOfRange, "h.hb:1:"},
      {"delay 1 2\n", HeartbeatScriptError::Syntax, "h.hb:1:"},
      {"delay 1 2 0\n", HeartbeatScriptError::OutOfRange, "h.hb:1:"},
      {"period 1\ndelay 1 2 5000\n", HeartbeatScriptError::OutOfRange, "h.hb:2:"},
      {"stop -1\n", HeartbeatScriptError::OutOfRange, "h.hb:1:"},
  };
  for (const auto& c : cases) {
    auto r = parse_heartbeat_script_text(c.text, "h.hb");
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.error().code, c.code) << c.text << " -> " << r.error().message;
    EXPECT_EQ(r.error().message.rfind(c.where, 0), 0u) << r.error().message;
  }
  EXPECT_EQ(parse_heartbeat_script("/nonexistent.hb").error().code,
            HeartbeatScriptError::FileNotFound);
  for (int i = 0; i <= static_cast<int>(HeartbeatScriptError::OutOfRange); ++i) {
    EXPECT_STRNE(to_string(static_cast<HeartbeatScriptError>(i)), "unknown heartbeat script error");
  }
}

}  // namespace
}  // namespace vigil::sim
