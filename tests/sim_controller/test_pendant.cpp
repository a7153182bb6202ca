// Pendant script: parsing, errors with file:line, and the per-cycle sampler.
#include <gtest/gtest.h>

#include "vigil/sim/pendant.hpp"

namespace vigil::sim {
namespace {

constexpr std::int64_t kMs = 1'000'000;

PendantScript ok(const std::string& t) {
  auto r = parse_pendant_text(t, "j.pnd", 7);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() ? std::move(r).value() : PendantScript{};
}

TEST(Pendant, ParsesEveryCommand) {
  const auto s =
      ok("# jog session\n"
         "0.0 MODE MANUAL\n"
         "0.5 JOG JOINT 2 + 50\n"
         "1.0 JOG WORLD X - 30   ; comment\n"
         "    JOG TOOL RZ + 20\n"
         "2.0 RELEASE\n"
         "2.1 SPEED 10\n"
         "3.0 ESTOP\n"
         "3.2 ESTOP HOLD\n"
         "3.4 ESTOP_RELEASE\n"
         "3.5 RESET\n"
         "4.0 mode auto\n"
         "4.5 START\n");
  ASSERT_EQ(s.events.size(), 12u);
  EXPECT_EQ(s.events[0].action, PendantAction::Mode);
  EXPECT_EQ(s.events[0].mode, firmware::Mode::Manual);
  EXPECT_EQ(s.events[1].action, PendantAction::Jog);
  EXPECT_EQ(s.events[1].jog_mode, firmware::JogMode::Joint);
  EXPECT_EQ(s.events[1].axis, 1);  // joint 2 -> index 1
  EXPECT_EQ(s.events[1].direction, 1);
  EXPECT_DOUBLE_EQ(s.events[1].speed_pct, 50.0);
  EXPECT_EQ(s.events[1].time_ns, 500 * kMs);
  EXPECT_EQ(s.events[2].jog_mode, firmware::JogMode::World);
  EXPECT_EQ(s.events[2].axis, 0);
  EXPECT_EQ(s.events[2].direction, -1);
  EXPECT_EQ(s.events[3].jog_mode, firmware::JogMode::Tool);
  EXPECT_EQ(s.events[3].axis, 5);
  EXPECT_EQ(s.events[3].time_ns, 1000 * kMs);  // no time: same as the previous line
  EXPECT_EQ(s.events[4].action, PendantAction::Release);
  EXPECT_EQ(s.events[5].action, PendantAction::Speed);
  EXPECT_EQ(s.events[6].action, PendantAction::EStop);
  EXPECT_EQ(s.events[7].action, PendantAction::EStopHold);
  EXPECT_EQ(s.events[8].action, PendantAction::EStopRelease);
  EXPECT_EQ(s.events[9].action, PendantAction::Reset);
  EXPECT_EQ(s.events[10].mode, firmware::Mode::Auto);
  EXPECT_EQ(s.events[10].line, 12u);
  EXPECT_EQ(s.events[11].action, PendantAction::Start);
  EXPECT_EQ(s.end_ns(), 4500 * kMs);
}

TEST(Pendant, ErrorsNameFileAndLine) {
  struct Case {
    std::string text;
    PendantError code;
    std::string where;
  };
  const std::vector<Case> cases = {
      {"0 MODE MANUAL\n1 FLY\n", PendantError::Syntax, "j.pnd:2:"},
      {"0 MODE SEMI\n", PendantError::Syntax, "j.pnd:1:"},
      {"0 MODE\n", PendantError::Syntax, "j.pnd:1:"},
      {"1.0 MODE MANUAL\n0.5 RELEASE\n", PendantError::TimeOrder, "j.pnd:2:"},
      {"-1 RELEASE\n", PendantError::OutOfRange, "j.pnd:1:"},
      {"0 JOG JOINT 9 + 50\n", PendantError::OutOfRange, "j.pnd:1:"},
      {"0 JOG JOINT 0 + 50\n", PendantError::OutOfRange, "j.pnd:1:"},
      {"0 JOG JOINT 2.5 + 50\n", PendantError::Syntax, "j.pnd:1:"},
      {"0 JOG JOINT 2 * 50\n", PendantError::Syntax, "j.pnd:1:"},
      {"0 JOG JOINT 2 + 150\n", PendantError::OutOfRange, "j.pnd:1:"},
      {"0 JOG JOINT 2 + fast\n", PendantError::Syntax, "j.pnd:1:"},
      {"0 JOG WORLD W + 10\n", PendantError::Syntax, "j.pnd:1:"},
      {"0 JOG BASE X + 10\n", PendantError::Syntax, "j.pnd:1:"},
      {"0 JOG JOINT 2 +\n", PendantError::Syntax, "j.pnd:1:"},
      {"0 RELEASE now\n", PendantError::Syntax, "j.pnd:1:"},
      {"0 ESTOP FOREVER\n", PendantError::Syntax, "j.pnd:1:"},
      {"0 START 3\n", PendantError::Syntax, "j.pnd:1:"},
      {"0 SPEED -5\n", PendantError::OutOfRange, "j.pnd:1:"},
      {"0.5\n", PendantError::Syntax, "j.pnd:1:"},
      {"1.2.3 RESET\n", PendantError::Syntax, "j.pnd:1:"},
  };
  for (const auto& c : cases) {
    auto r = parse_pendant_text(c.text, "j.pnd", 7);
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.error().code, c.code) << c.text << " -> " << r.error().message;
    EXPECT_EQ(r.error().message.rfind(c.where, 0), 0u) << c.text << " -> " << r.error().message;
  }
  auto f = parse_pendant("/nonexistent/x.pnd", 7);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().code, PendantError::FileNotFound);
}

TEST(Pendant, SamplerHoldsKeysAndPulsesPresses) {
  const auto s =
      ok("0.0 MODE MANUAL\n0.1 JOG JOINT 3 - 40\n0.2 RELEASE\n0.3 ESTOP\n"
         "0.4 ESTOP HOLD\n0.5 ESTOP_RELEASE\n0.5 RESET\n0.6 START\n");
  PendantSampler p(s);
  firmware::PendantInput in;
  p.sample(0, in);
  EXPECT_EQ(in.mode_switch, firmware::Mode::Manual);
  EXPECT_EQ(in.jog_direction, 0);
  p.sample(96 * kMs, in);
  EXPECT_EQ(in.jog_direction, 0);
  p.sample(112 * kMs, in);
  EXPECT_EQ(in.jog_mode, firmware::JogMode::Joint);
  EXPECT_EQ(in.jog_axis, 2);
  EXPECT_EQ(in.jog_direction, -1);
  EXPECT_DOUBLE_EQ(in.jog_speed_pct, 40.0);
  p.sample(128 * kMs, in);
  EXPECT_EQ(in.jog_direction, -1);  // held between events
  p.sample(208 * kMs, in);
  EXPECT_EQ(in.jog_direction, 0);
  p.sample(304 * kMs, in);
  EXPECT_TRUE(in.estop_pressed);  // momentary press: one sample
  p.sample(320 * kMs, in);
  EXPECT_FALSE(in.estop_pressed);
  p.sample(400 * kMs, in);
  EXPECT_TRUE(in.estop_pressed);
  p.sample(480 * kMs, in);
  EXPECT_TRUE(in.estop_pressed);  // held
  EXPECT_FALSE(p.finished());
  p.sample(500 * kMs, in);
  EXPECT_FALSE(in.estop_pressed);
  EXPECT_TRUE(in.reset_pressed);
  p.sample(516 * kMs, in);
  EXPECT_FALSE(in.reset_pressed);
  EXPECT_FALSE(in.start_pressed);
  p.sample(608 * kMs, in);
  EXPECT_TRUE(in.start_pressed);
  p.sample(624 * kMs, in);
  EXPECT_FALSE(in.start_pressed);
  EXPECT_TRUE(p.finished());
}

TEST(PendantErrors, HaveNames) {
  for (int i = 0; i <= static_cast<int>(PendantError::TimeOrder); ++i) {
    EXPECT_STRNE(to_string(static_cast<PendantError>(i)), "unknown pendant error");
  }
}

}  // namespace
}  // namespace vigil::sim
