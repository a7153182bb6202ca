// Reports are read tolerantly; the verdict applies every expectation and says why.
#include <gtest/gtest.h>

#include "test_util.hpp"
#include "vigil/scenario/reports.hpp"

namespace vs = vigil::scenario;
using json = nlohmann::json;

namespace {

vs::RunOutcome run(bool with_watchdog, const json& controller, const json& watchdog = json()) {
  vs::RunOutcome r;
  r.ran = true;
  r.with_watchdog = with_watchdog;
  r.controller = vs::parse_controller_report(controller);
  if (!watchdog.is_null()) r.watchdog = vs::parse_watchdog_report(watchdog);
  return r;
}

json ctl(std::uint64_t contacts, double min_mm, bool completed = true, double msmin = 100.0,
         const char* stop = "none", std::uint64_t degradations = 0) {
  return {{"cycles", 500},
          {"period_ms", 16},
          {"contacts", contacts},
          {"min_true_clearance_mm", min_mm},
          {"min_true_clearance_pair", "probe/0 - table_top/0"},
          {"program_completed", completed},
          {"monitor_speed_min", msmin},
          {"stop_reason", stop},
          {"degradations", degradations}};
}

json wd(std::uint64_t estops, std::uint64_t requests, std::uint64_t warnings) {
  return {{"states_received", 250},
          {"estops", estops},
          {"speed_requests", requests},
          {"warnings", warnings},
          {"min_predicted_clearance_mm", 12.5},
          {"query_us", {{"p50", 40}, {"p99", 90}, {"max", 200}}}};
}

vs::Scenario scenario(bool danger, bool program = true) {
  vs::Scenario s;
  s.name = "x";
  s.danger = danger;
  s.input = program ? vs::InputKind::Program : vs::InputKind::Pendant;
  s.expect_program_completed = !danger && program;
  return s;
}

bool mentions(const vs::Judgement& j, const std::string& needle) {
  for (const auto& r : j.reasons)
    if (r.find(needle) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(Reports, ParseFieldsAndNestedMonitor) {
  const auto c = vs::parse_controller_report(ctl(3, -1.5, false, 40.0, "estop_host"));
  EXPECT_EQ(c.contacts, 3u);
  EXPECT_DOUBLE_EQ(*c.min_true_clearance_mm, -1.5);
  EXPECT_EQ(c.min_true_clearance_pair, "probe/0 - table_top/0");
  EXPECT_EQ(c.program_completed, false);
  EXPECT_EQ(c.stop_reason, "estop_host");
  const auto w = vs::parse_watchdog_report(
      {{"monitor", {{"estops", 1}, {"warnings", 4}, {"query_us", {{"p99", 80}}}}}});
  EXPECT_EQ(w.estops, 1u);
  EXPECT_EQ(w.warnings, 4u);
  EXPECT_DOUBLE_EQ(*w.query_us_p99, 80.0);
  EXPECT_FALSE(w.speed_requests.has_value());
}

TEST(Reports, FilesMissingOrMalformed) {
  vs::testing::TempDir d;
  auto missing = vs::read_controller_report(d.path() / "none.json");
  ASSERT_TRUE(missing.ok());
  EXPECT_FALSE(missing->present);
  const auto bad = d.write("bad.json", "{\"cycles\": ");
  auto r = vs::read_watchdog_report(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("bad.json"), std::string::npos);
}

TEST(Verdict, DangerousPassesWithNoContactWithAndContactsWithout) {
  const auto with = run(true, ctl(0, 14.0, false, 100.0, "estop_host"), wd(1, 0, 5));
  const auto without = run(false, ctl(37, -12.0, false));
  const auto j = vs::judge(scenario(true), &with, &without);
  EXPECT_EQ(j.verdict, vs::Verdict::Pass) << (j.reasons.empty() ? "" : j.reasons[0]);
  EXPECT_EQ(j.false_stops, 0u);
}

TEST(Verdict, ContactWithWatchdogFails) {
  const auto with = run(true, ctl(2, -0.8), wd(1, 0, 5));
  const auto without = run(false, ctl(37, -12.0));
  const auto j = vs::judge(scenario(true), &with, &without);
  EXPECT_EQ(j.verdict, vs::Verdict::Fail);
  EXPECT_TRUE(mentions(j, "2 contact cycles"));
  EXPECT_TRUE(mentions(j, "-0.8 mm"));
}

TEST(Verdict, DangerousWithoutContactInBaselineProvesNothing) {
  const auto with = run(true, ctl(0, 30.0), wd(0, 0, 0));
  const auto without = run(false, ctl(0, 8.0));
  const auto j = vs::judge(scenario(true), &with, &without);
  EXPECT_EQ(j.verdict, vs::Verdict::Fail);
  EXPECT_TRUE(mentions(j, "proves nothing"));
}

TEST(Verdict, SafeProgramFalseStopsAndSlowDowns) {
  const auto without = run(false, ctl(0, 60.0));
  {
    const auto with = run(true, ctl(0, 60.0, false, 0.0, "estop_host"), wd(1, 0, 0));
    const auto j = vs::judge(scenario(false), &with, &without);
    EXPECT_EQ(j.verdict, vs::Verdict::Fail);
    EXPECT_TRUE(mentions(j, "false stop"));
    EXPECT_TRUE(mentions(j, "program not completed"));
    EXPECT_EQ(j.false_stops, 1u);
  }
  {
    const auto with = run(true, ctl(0, 60.0, true, 70.0), wd(0, 2, 3));
    const auto j = vs::judge(scenario(false), &with, &without);
    EXPECT_EQ(j.verdict, vs::Verdict::Fail);
    EXPECT_TRUE(mentions(j, "2 speed requests"));
    EXPECT_TRUE(mentions(j, "monitor speed fell to 70"));
    EXPECT_EQ(j.false_stops, 2u);
  }
  {
    const auto with = run(true, ctl(0, 60.0, true, 80.0, "none", 1), wd(0, 0, 0));
    const auto j = vs::judge(scenario(false), &with, &without);
    EXPECT_TRUE(mentions(j, "heartbeat supervision degraded"));
    EXPECT_EQ(j.false_stops, 1u);
  }
  {
    // Warnings alone (pendant beeps) are not a stop or a slow-down.
    const auto with = run(true, ctl(0, 60.0), wd(0, 0, 4));
    const auto j = vs::judge(scenario(false), &with, &without);
    EXPECT_EQ(j.verdict, vs::Verdict::Pass);
    EXPECT_EQ(j.false_stops, 0u);
  }
}

TEST(Verdict, SafeScenarioWithContactsInBaselineIsMislabelled) {
  const auto with = run(true, ctl(0, 60.0), wd(0, 0, 0));
  const auto without = run(false, ctl(4, -2.0));
  const auto j = vs::judge(scenario(false), &with, &without);
  EXPECT_EQ(j.verdict, vs::Verdict::Fail);
  EXPECT_TRUE(mentions(j, "marked safe"));
}

TEST(Verdict, MissingGroundTruthOrFailedRunIsAnError) {
  auto with = run(true, {{"cycles", 10}}, wd(0, 0, 0));
  auto j = vs::judge(scenario(true), &with, nullptr);
  EXPECT_EQ(j.verdict, vs::Verdict::Error);
  EXPECT_TRUE(mentions(j, "no 'contacts'"));
  vs::RunOutcome failed;
  failed.failure = "controller did not finish";
  j = vs::judge(scenario(true), nullptr, &failed);
  EXPECT_EQ(j.verdict, vs::Verdict::Error);
  EXPECT_TRUE(mentions(j, "did not finish"));
}

TEST(Verdict, FrozenAlarmMustComeDuringTheRun) {
  auto s = scenario(true, false);
  s.expect_frozen_alarm = true;
  json w = wd(1, 0, 0);
  w["frozen_controller_alarms"] = 0;
  auto with = run(true, ctl(0, 12.0, false), w);
  with.frozen_resumed = 0;
  const auto without = run(false, ctl(40, -20.0, false));
  const auto j = vs::judge(s, &with, &without);
  EXPECT_EQ(j.verdict, vs::Verdict::Fail);
  ASSERT_EQ(j.reasons.size(), 1u);
  EXPECT_NE(
      j.reasons[0].find("no frozen-controller alarm during the run (frozen_controller_alarms 0"),
      std::string::npos)
      << j.reasons[0];
  // The alarm at the end of a run (the controller exits first) never resumes: not enough.
  w["frozen_controller_alarms"] = 1;
  auto at_end = run(true, ctl(0, 12.0, false), w);
  at_end.frozen_resumed = 0;
  EXPECT_EQ(vs::judge(s, &at_end, &without).verdict, vs::Verdict::Fail);
  // Without the event file the count is unknown, and says so.
  const auto unknown = run(true, ctl(0, 12.0, false), w);
  const auto ju = vs::judge(s, &unknown, &without);
  ASSERT_EQ(ju.reasons.size(), 1u);
  EXPECT_NE(ju.reasons[0].find("unknown: no event file"), std::string::npos) << ju.reasons[0];
  w["frozen_controller_alarms"] = 2;
  auto alarmed = run(true, ctl(0, 12.0, false), w);
  alarmed.frozen_resumed = 1;
  EXPECT_EQ(vs::judge(s, &alarmed, &without).verdict, vs::Verdict::Pass);
  // Not expected: no alarm is fine.
  s.expect_frozen_alarm = false;
  EXPECT_EQ(vs::judge(s, &with, &without).verdict, vs::Verdict::Pass);
}
