// Battery summary: the JSON fields the issue asks for, and the markdown table.
#include <gtest/gtest.h>

#include <cmath>

#include "vigil/scenario/plot.hpp"
#include "vigil/scenario/runner.hpp"

namespace vs = vigil::scenario;
using json = nlohmann::json;

namespace {

vs::ScenarioResult result(const std::string& name, bool danger, std::uint64_t with_contacts,
                          std::uint64_t without_contacts, std::uint64_t speed_requests) {
  vs::ScenarioResult r;
  r.scenario.name = name;
  r.scenario.base_name = name;
  r.scenario.danger = danger;
  r.scenario.input = vs::InputKind::Program;
  r.scenario.expect_program_completed = !danger;
  r.has_with = r.has_without = true;
  r.with.ran = r.without.ran = true;
  r.without.with_watchdog = false;
  r.with.controller =
      vs::parse_controller_report({{"contacts", with_contacts},
                                   {"min_true_clearance_mm", 12.34},
                                   {"program_completed", !danger},
                                   {"monitor_speed_min", speed_requests ? 50.0 : 100.0},
                                   {"stop_reason", "none"},
                                   {"cycles", 100}});
  r.with.watchdog = vs::parse_watchdog_report(
      {{"estops", danger ? 1 : 0}, {"speed_requests", speed_requests}, {"warnings", 3}});
  r.without.controller = vs::parse_controller_report({{"contacts", without_contacts},
                                                      {"min_true_clearance_mm", -4.0},
                                                      {"program_completed", false}});
  r.judgement = vs::judge(r.scenario, &r.with, &r.without);
  return r;
}

}  // namespace

TEST(Summary, JsonTotals) {
  std::vector<vs::ScenarioResult> rs{result("a", true, 0, 20, 0), result("b", true, 3, 10, 0),
                                     result("c", false, 0, 0, 2), result("d", true, 0, 0, 0)};
  const json j = vs::summary_json(rs, 12.3, "vigil-scenario battery");
  EXPECT_EQ(j["scenarios"], 4);
  EXPECT_EQ(j["dangerous_scenarios"], 3);
  EXPECT_EQ(j["contacts_with_watchdog"], 3);
  EXPECT_EQ(j["scenarios_with_contacts_without_watchdog"], 2);
  EXPECT_EQ(j["false_stops"], 2);
  EXPECT_EQ(j["passed"], 1);
  EXPECT_EQ(j["failed"], 3);
  ASSERT_EQ(j["rows"].size(), 4u);
  const json& row = j["rows"][1];
  EXPECT_EQ(row["name"], "b");
  EXPECT_EQ(row["danger"], true);
  EXPECT_EQ(row["contacts_with_watchdog"], 3);
  EXPECT_EQ(row["contacts_without_watchdog"], 10);
  EXPECT_DOUBLE_EQ(row["min_true_clearance_mm_with"].get<double>(), 12.3);
  EXPECT_EQ(row["estops"], 1);
  EXPECT_EQ(row["warnings"], 3);
  EXPECT_EQ(row["verdict"], "FAIL");
  EXPECT_TRUE(row.contains("with_watchdog"));
  EXPECT_TRUE(row["with_watchdog"].contains("wall_s"));
}

TEST(Summary, MarkdownTableHasARowPerScenarioAndTheReasons) {
  std::vector<vs::ScenarioResult> rs{result("alpha", true, 0, 20, 0),
                                     result("beta", false, 0, 0, 2)};
  const std::string md = vs::summary_markdown(rs, 5.0, "cmd");
  EXPECT_NE(md.find("| alpha | yes |"), std::string::npos) << md;
  EXPECT_NE(md.find("| beta | no |"), std::string::npos);
  EXPECT_NE(md.find("false stops"), std::string::npos);
  EXPECT_NE(md.find("## Why"), std::string::npos);
  EXPECT_NE(md.find("2 speed requests"), std::string::npos);
  EXPECT_NE(md.find("`cmd`"), std::string::npos);
}

TEST(Summary, ARunKindThatNeverHappenedIsNotRunNeverZero) {
  // --no-watchdog: only the baseline ran.
  vs::ScenarioResult only_without = result("a", true, 0, 20, 0);
  only_without.has_with = false;
  only_without.judgement = vs::judge(only_without.scenario, nullptr, &only_without.without);
  const json j = vs::summary_json({only_without}, 1.0, "vigil-scenario run a --no-watchdog");
  EXPECT_EQ(j["runs_with_watchdog"], 0);
  EXPECT_EQ(j["contacts_with_watchdog"], "not run");
  EXPECT_EQ(j["scenarios_with_contacts_without_watchdog"], 1);
  EXPECT_TRUE(j["rows"][0]["contacts_with_watchdog"].is_null());
  EXPECT_NE(vs::verdict_line(only_without).find("with: not run"), std::string::npos)
      << vs::verdict_line(only_without);
  const std::string md = vs::summary_markdown({only_without}, 1.0, "t");
  EXPECT_NE(md.find("| contacts with watchdog (cycles, all runs) | not run |"), std::string::npos)
      << md;
  EXPECT_EQ(md.find("| contacts with watchdog (cycles, all runs) | 0 |"), std::string::npos) << md;
  // --no-baseline: only the run with the watchdog.
  vs::ScenarioResult only_with = result("b", true, 0, 20, 0);
  only_with.has_without = false;
  only_with.judgement = vs::judge(only_with.scenario, &only_with.with, nullptr);
  const json k = vs::summary_json({only_with}, 1.0, "vigil-scenario run b --no-baseline");
  EXPECT_EQ(k["contacts_with_watchdog"], 0);
  EXPECT_EQ(k["scenarios_with_contacts_without_watchdog"], "not run");
  EXPECT_NE(vs::verdict_line(only_with).find("without: not run"), std::string::npos)
      << vs::verdict_line(only_with);
}

TEST(Summary, StopsAndSlowDownsAreCountedByCause) {
  std::vector<vs::ScenarioResult> rs{result("a", true, 0, 20, 0), result("b", true, 0, 10, 0)};
  rs[0].with.watchdog = vs::parse_watchdog_report(
      {{"estops", 1},
       {"stops_by_cause",
        {{"predicted_violation", 1}, {"unproven_within_budget", 0}, {"link_fault", 0}}},
       {"slowdowns_by_cause", {{"predicted_violation", 2}}},
       {"frozen_controller_alarms", 1},
       {"samples_over_period", 3},
       {"monitor", {{"budget_exhausted_samples", 7}}},
       {"decisions", json::array({{{"kind", "slow-down"},
                                   {"time_s", 1.0},
                                   {"cause", "predicted_violation"},
                                   {"pair", "a <-> b"},
                                   {"now_mm", 40.0},
                                   {"predicted_mm", 18.0},
                                   {"d_low_mm", 20.0}},
                                  {{"kind", "e-stop"},
                                   {"time_s", 2.5},
                                   {"cause", "predicted_violation"},
                                   {"pair", "p <-> t"},
                                   {"now_mm", 31.2},
                                   {"predicted_mm", 19.4},
                                   {"d_low_mm", 20.0}}})}});
  rs[1].with.watchdog = vs::parse_watchdog_report(
      {{"estops", 1}, {"stops_by_cause", {{"unproven_within_budget", 1}, {"link_fault", 1}}}});
  rs[1].without.controller =
      vs::parse_controller_report({{"contacts", 10}, {"stop_reason", "native_obstacle"}});
  const json j = vs::summary_json(rs, 1.0, "x");
  EXPECT_EQ(j["stops_by_cause"]["predicted_violation"], 1);
  EXPECT_EQ(j["stops_by_cause"]["unproven_within_budget"], 1);
  EXPECT_EQ(j["stops_by_cause"]["link_fault"], 1);
  EXPECT_EQ(j["stops_by_cause"]["query_failed"], 0);
  EXPECT_EQ(j["slowdowns_by_cause"]["predicted_violation"], 2);
  EXPECT_EQ(j["frozen_controller_alarms"], 1);
  EXPECT_EQ(j["samples_over_period"], 3);
  EXPECT_EQ(j["budget_exhausted_samples"], 7);
  EXPECT_EQ(j["controller_stops_without_watchdog"]["native_obstacle"], 1);
  // The first e-stop (not the earlier slow-down) is the one a row names.
  const std::string first = j["rows"][0]["with_watchdog"]["first_decision"];
  EXPECT_NE(first.find(
                "e-stop predicted_violation p <-> t now 31.2 mm predicted >= 19.4 mm (d_low 20.0)"),
            std::string::npos)
      << first;
  const std::string md = vs::summary_markdown(rs, 1.0, "x");
  for (const char* s :
       {"## Stops and slow-downs by cause", "| predicted violation of a pair's d_low | 1 | 2 |",
        "| unproven within the query budget | 1 | 0 |", "| frozen controller (alarms) | 1 |",
        "native_obstacle 1", "## First stop or slow-down per scenario", "**a**: e-stop"})
    EXPECT_NE(md.find(s), std::string::npos) << s << "\n" << md;
}

TEST(Summary, ClosestPairIsRelativeToItsThresholds) {
  // A self pair at 15 mm (d_low 3) is nearer in millimetres; the probe at 25 mm against its
  // d_low of 20 is nearer its thresholds, and is the one the column names.
  vs::PairSeries self, probe;
  self.name = "link2/upper_arm <-> link4/forearm";
  self.d_low_mm = 3.0;
  self.d_high_mm = 50.0;
  self.clearance_mm = {30.0, 15.0, 20.0};
  self.worst = (15.0 - 3.0) / (50.0 - 3.0);
  probe.name = "table_top/table_plate <-> probe/probe_body";
  probe.d_low_mm = 20.0;
  probe.d_high_mm = 50.0;
  probe.clearance_mm = {80.0, std::nan(""), 25.0};
  probe.worst = (25.0 - 20.0) / (50.0 - 20.0);
  const auto c = vs::closest_relative({self, probe});
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->name, probe.name);
  EXPECT_DOUBLE_EQ(c->min_clearance_mm, 25.0);
  EXPECT_DOUBLE_EQ(c->d_low_mm, 20.0);
  EXPECT_DOUBLE_EQ(c->margin_to_d_low_mm(), 5.0);
  EXPECT_FALSE(vs::closest_relative({}).has_value());

  vs::ScenarioResult r = result("near-table", true, 0, 5, 0);
  r.with.controller.min_true_clearance_pair =
      self.name;  // the absolute minimum: not what the column shows
  r.with.closest_relative = c;
  const std::string md = vs::summary_markdown({r}, 1.0, "x");
  EXPECT_NE(md.find("| closest to d_low (with) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| table_top/table_plate <-> probe/probe_body: 25.0 mm, d_low 20.0 (+5.0) |"),
            std::string::npos)
      << md;
  const json row = vs::summary_json({r}, 1.0, "x")["rows"][0]["with_watchdog"];
  ASSERT_TRUE(row["closest_pair_relative"].is_object()) << row.dump(2);
  EXPECT_EQ(row["closest_pair_relative"]["pair"], probe.name);
  EXPECT_DOUBLE_EQ(row["closest_pair_relative"]["margin_to_d_low_mm"].get<double>(), 5.0);
  // Inside d_low: a negative margin.
  r.with.closest_relative = vs::ClosestPair{probe.name, 12.5, 20.0, 50.0};
  EXPECT_NE(vs::summary_markdown({r}, 1.0, "x").find("12.5 mm, d_low 20.0 (-7.5)"),
            std::string::npos);
  // No trace: a dash, never a made-up pair.
  r.with.closest_relative.reset();
  EXPECT_TRUE(vs::summary_json({r}, 1.0, "x")["rows"][0]["with_watchdog"]["closest_pair_relative"]
                  .is_null());
}
