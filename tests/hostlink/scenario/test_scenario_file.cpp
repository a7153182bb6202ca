// Scenario files: strict fields, errors with file:line, matrix expansion, name resolution.
#include <gtest/gtest.h>

#include "test_util.hpp"
#include "vigil/scenario/scenario.hpp"

namespace vs = vigil::scenario;
using vs::testing::TempDir;

namespace {

const char* kMatrix = R"(description: jog the probe into the table
pendant: jog.pendant
vars: {depth_mm: 20}
speeds: {slow: 10, medium: 50, full: 100}
links: [clean, delay50, delay100, jitter_loss]
duration_s: 6
expect: {danger: true}
)";

}  // namespace

TEST(ScenarioFile, MatrixExpandsSpeedsTimesLinks) {
  TempDir d;
  d.write("jog.pendant", "0.5 jog joint 1 + {{speed_pct}}\n");
  const auto f = d.write("jog-table.yaml", kMatrix);
  auto r = vs::load_scenario_file(f);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 12u);
  EXPECT_EQ((*r)[0].name, "jog-table.slow.clean");
  EXPECT_EQ((*r)[11].name, "jog-table.full.jitter_loss");
  for (const auto& s : *r) {
    EXPECT_EQ(s.base_name, "jog-table");
    EXPECT_TRUE(s.danger);
    EXPECT_FALSE(s.expect_program_completed);
    EXPECT_EQ(s.input, vs::InputKind::Pendant);
    EXPECT_DOUBLE_EQ(s.duration_s, 6.0);
    EXPECT_DOUBLE_EQ(s.vars.at("speed_pct"), s.speed_pct);
    EXPECT_DOUBLE_EQ(s.vars.at("depth_mm"), 20.0);
  }
  const auto& d100 = (*r)[2];
  EXPECT_EQ(d100.speed_label, "slow");
  EXPECT_DOUBLE_EQ(d100.speed_pct, 10.0);
  EXPECT_EQ(d100.link_label, "delay100");
  EXPECT_DOUBLE_EQ(d100.link.delay_ms, 100.0);
  const auto& jl = (*r)[3];
  EXPECT_GT(jl.link.jitter_ms, 0.0);
  EXPECT_GT(jl.link.loss, 0.0);
  // Link variants of one speed share their baseline; speeds do not.
  EXPECT_EQ((*r)[0].baseline_key(), (*r)[3].baseline_key());
}

TEST(ScenarioFile, SingleScenarioWithCustomLinkAndFaults) {
  TempDir d;
  d.write("p.prog", "SPEED {{speed_pct}}\n");
  d.write("tl.txt", "0 delay 10\n");
  const auto f = d.write("safe.yaml", R"(name: safe-scan
program: p.prog
speed: 100
link: {name: lossy, profile: delay50, loss: 0.2, outages: ["1.5:0.25"], timeline: tl.txt, seed: 7, side: both}
faults: [{at_s: 3, kind: SIGSTOP}, {at_s: 1, kind: kill}]
expect: {danger: false}
controller_args: [--noise]
)");
  auto r = vs::load_scenario_file(f);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 1u);
  const auto& s = (*r)[0];
  EXPECT_EQ(s.name, "safe-scan");
  EXPECT_EQ(s.link_label, "lossy");
  EXPECT_DOUBLE_EQ(s.link.delay_ms, 50.0);
  EXPECT_DOUBLE_EQ(s.link.loss, 0.2);
  ASSERT_EQ(s.link.outages.size(), 1u);
  EXPECT_EQ(s.link.seed, 7u);
  EXPECT_EQ(s.link.side, vs::LinkSide::Both);
  EXPECT_EQ(s.link.timeline, (d.path() / "tl.txt").lexically_normal());
  ASSERT_EQ(s.faults.size(), 2u);
  EXPECT_EQ(s.faults[0].kind, vs::FaultKind::Kill);  // sorted by time
  EXPECT_EQ(s.faults[1].kind, vs::FaultKind::Stop);
  EXPECT_TRUE(s.expect_program_completed);  // safe program: must complete by default
  EXPECT_EQ(s.controller_args, std::vector<std::string>{"--noise"});
}

struct BadCase {
  const char* yaml;
  const char* needle;
  int line;
};

class ScenarioFileErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(ScenarioFileErrors, NameFileLineAndField) {
  TempDir d;
  d.write("p.prog", "x\n");
  const auto f = d.write("bad.yaml", GetParam().yaml);
  auto r = vs::load_scenario_file(f);
  ASSERT_FALSE(r.ok());
  const std::string& m = r.error().message;
  EXPECT_NE(m.find(GetParam().needle), std::string::npos) << m;
  if (GetParam().line > 0) {
    EXPECT_NE(m.find("bad.yaml:" + std::to_string(GetParam().line)), std::string::npos) << m;
  }
}

INSTANTIATE_TEST_SUITE_P(
    All, ScenarioFileErrors,
    ::testing::Values(
        BadCase{"program: p.prog\nexpect: {danger: true}\nspeeed: 3\n", "unknown key 'speeed'", 3},
        BadCase{"program: p.prog\n", "missing 'expect'", 1},
        BadCase{"program: p.prog\nexpect: {}\n", "danger", 2},
        BadCase{"program: p.prog\nexpect: {danger: maybe}\n", "true or false", 2},
        BadCase{"program: nothere.prog\nexpect: {danger: true}\n", "does not exist", 1},
        BadCase{"program: p.prog\nspeed: 150\nexpect: {danger: true}\n", "out of range", 2},
        BadCase{"program: p.prog\nduration_s: abc\nexpect: {danger: true}\n", "must be a number",
                2},
        BadCase{"program: p.prog\nlinks: [clean, wobbly]\nexpect: {danger: true}\n",
                "unknown link profile 'wobbly'", 2},
        BadCase{"program: p.prog\nlink: {loss: 2}\nexpect: {danger: true}\n", "out of range", 2},
        BadCase{"program: p.prog\nlink: {outages: [\"1.0\"]}\nexpect: {danger: true}\n",
                "START_S:DURATION_S", 2},
        BadCase{"program: p.prog\nfaults: [{at_s: 1, kind: nuke}]\nexpect: {danger: true}\n",
                "fault kind", 2},
        BadCase{"program: p.prog\npendant: p.prog\nexpect: {danger: true}\n", "not both", 2},
        BadCase{"program: p.prog\nspeeds: {}\nexpect: {danger: true}\n", "must map labels", 2},
        BadCase{"program: [p.prog\n", "bad.yaml:", -1},
        BadCase{"program: p.prog\ninitial_joints_deg: [1, 2, 3]\nexpect: {danger: true}\n",
                "6 to 8 joint values", 2},
        BadCase{"name: bad name\nprogram: p.prog\nexpect: {danger: true}\n", "may only hold", 1},
        BadCase{"program: p.prog\nlink: {loss: 0.2, burst: 0.5}\nexpect: {danger: true}\n",
                "'burst' = 0.5 is out of range", 2},
        BadCase{"program: p.prog\nlink: {loss: 0.2, direction: up}\nexpect: {danger: true}\n",
                "'direction' must be tx, rx or both", 2},
        BadCase{"program: p.prog\nfaults: [{at_s: 1, kind: stop, target: pc}]\nexpect: {danger: "
                "true}\n",
                "fault target must be watchdog or controller", 2},
        BadCase{"program: p.prog\nfaults: [{at_s: 1, kind: kill, target: controller}]\n"
                "expect: {danger: true}\n",
                "a controller fault must be stop or cont, got 'kill'", 2},
        BadCase{"program: p.prog\nfaults: [{at_s: 1, kind: stop, target: controller}]\n"
                "expect: {danger: true}\n",
                "has no 'cont' after it", 2},
        BadCase{"program: p.prog\nfaults: [{at_s: 1, kind: cont, target: controller}]\n"
                "expect: {danger: true}\n",
                "'cont' without a 'stop'", 2},
        BadCase{"program: p.prog\nload: 2.5\nexpect: {danger: true}\n", "whole number", 2},
        BadCase{"program: p.prog\nload: 17\nexpect: {danger: true}\n",
                "'load' = 17 is out of range", 2},
        BadCase{"program: p.prog\nexpect: {danger: true, frozen_alarm: often}\n", "true or false",
                2},
        BadCase{"base: ../other.yaml\nexpect: {danger: true}\n", "in the same folder", 1},
        BadCase{"base: missing.yaml\nexpect: {danger: true}\n", "'base':", 1},
        BadCase{"base: bad.yaml\n", "this file itself", 1}));

TEST(ScenarioFile, BaseFileIsInheritedKeyByKey) {
  TempDir d;
  d.write("jog.pendant", "0.5 jog joint 1 + {{speed_pct}}\n");
  d.write("jog-table.yaml", kMatrix);
  d.write("blind-jog-table.yaml",
          "base: jog-table.yaml\ndescription: blind\nspeeds: {full: 100}\nlinks: [blind, bursty, "
          "bursty_heavy]\n"
          "load: 2\n");
  auto r = vs::load_scenario_file(d.path() / "blind-jog-table.yaml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 3u);  // the base's 3 speeds x 4 links are replaced
  const auto& blind = (*r)[0];
  EXPECT_EQ(blind.name, "blind-jog-table.full.blind");  // the name is this file's, not the base's
  EXPECT_EQ(blind.description, "blind");
  EXPECT_EQ(blind.input, vs::InputKind::Pendant);  // inherited
  EXPECT_EQ(blind.input_template, (d.path() / "jog.pendant").lexically_normal());
  EXPECT_DOUBLE_EQ(blind.duration_s, 6.0);
  EXPECT_DOUBLE_EQ(blind.vars.at("depth_mm"), 20.0);
  EXPECT_TRUE(blind.danger);
  EXPECT_EQ(blind.load, 2);
  EXPECT_DOUBLE_EQ(blind.link.loss, 0.95);
  EXPECT_EQ(blind.link.direction, vs::LinkDirection::Rx);
  EXPECT_EQ(blind.link.side, vs::LinkSide::Watchdog);
  EXPECT_DOUBLE_EQ((*r)[1].link.loss, 0.2);
  EXPECT_DOUBLE_EQ((*r)[1].link.burst, 4.0);
  EXPECT_EQ((*r)[1].link.direction, vs::LinkDirection::Both);
  EXPECT_DOUBLE_EQ((*r)[2].link.loss, 0.3);
  EXPECT_DOUBLE_EQ((*r)[2].link.burst, 8.0);
  // A base of a base is refused (one level only).
  d.write("twice.yaml", "base: blind-jog-table.yaml\n");
  auto twice = vs::load_scenario_file(d.path() / "twice.yaml");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("one level only"), std::string::npos)
      << twice.error().message;
  // An error in the base names the base's own file and line.
  d.write("broken.yaml", "pendant: jog.pendant\nspeed: 500\nexpect: {danger: true}\n");
  d.write("child.yaml", "base: broken.yaml\nspeed: 50\n");
  auto child = vs::load_scenario_file(d.path() / "child.yaml");
  ASSERT_FALSE(child.ok());
  EXPECT_NE(child.error().message.find("broken.yaml:2"), std::string::npos)
      << child.error().message;
  EXPECT_NE(child.error().message.find("child.yaml:1"), std::string::npos) << child.error().message;
}

TEST(ScenarioFile, ControllerFaultsLinkDirectionAndFrozenExpectation) {
  TempDir d;
  d.write("p.prog", "x\n");
  auto r = vs::parse_scenario_text(
      "program: p.prog\nlink: {loss: 0.3, burst: 6, direction: tx}\n"
      "faults: [{at_s: 2.8, kind: cont, target: controller}, {at_s: 0.8, kind: stop, target: "
      "controller},"
      " {at_s: 1, kind: stop}]\nexpect: {danger: true, frozen_alarm: true}\n",
      d.path() / "f.yaml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const auto& s = (*r)[0];
  EXPECT_DOUBLE_EQ(s.link.burst, 6.0);
  EXPECT_EQ(s.link.direction, vs::LinkDirection::Tx);
  EXPECT_TRUE(s.link.impaired());
  ASSERT_EQ(s.faults.size(), 3u);
  EXPECT_EQ(s.faults[0].target, vs::FaultTarget::Controller);
  EXPECT_EQ(s.faults[0].kind, vs::FaultKind::Stop);
  EXPECT_EQ(s.faults[1].target, vs::FaultTarget::Watchdog);  // the default target
  EXPECT_EQ(s.faults[2].kind, vs::FaultKind::Cont);
  EXPECT_TRUE(s.expect_frozen_alarm);
  EXPECT_EQ(s.load, 0);
}

TEST(ScenarioFile, MissingFile) {
  auto r = vs::load_scenario_file("/nonexistent/x.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, vs::ScenarioError::FileNotFound);
}

TEST(ScenarioFile, BatteryAndResolve) {
  TempDir d;
  d.write("jog.pendant", "x\n");
  d.write("b.yaml", kMatrix);
  d.write("a.yaml", "pendant: jog.pendant\nexpect: {danger: false}\n");
  d.write("notes.txt", "not a scenario\n");
  auto all = vs::load_battery(d.path());
  ASSERT_TRUE(all.ok()) << all.error().message;
  EXPECT_EQ(all->size(), 13u);
  EXPECT_EQ((*all)[0].name, "a");
  EXPECT_EQ(vs::resolve("b", d.path())->size(), 12u);
  EXPECT_EQ(vs::resolve("b.full.delay50", d.path())->size(), 1u);
  EXPECT_EQ(vs::resolve("b.*.clean", d.path())->size(), 3u);
  EXPECT_EQ(vs::resolve((d.path() / "a.yaml").string(), d.path())->size(), 1u);
  auto none = vs::resolve("zzz", d.path());
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, vs::ScenarioError::NotFound);
}

TEST(ScenarioFile, DuplicateNamesAcrossFilesAreRejected) {
  TempDir d;
  d.write("jog.pendant", "x\n");
  d.write("a.yaml", "name: same\npendant: jog.pendant\nexpect: {danger: false}\n");
  d.write("b.yaml", "name: same\npendant: jog.pendant\nexpect: {danger: false}\n");
  auto all = vs::load_battery(d.path());
  ASSERT_FALSE(all.ok());
  EXPECT_NE(all.error().message.find("'same'"), std::string::npos);
}

TEST(Glob, Matches) {
  EXPECT_TRUE(vs::glob_match("*", "anything"));
  EXPECT_TRUE(vs::glob_match("jog-*.full.*", "jog-joint-table.full.delay50"));
  EXPECT_FALSE(vs::glob_match("jog-*.full.*", "jog-joint-table.slow.delay50"));
  EXPECT_TRUE(vs::glob_match("a?c", "abc"));
  EXPECT_FALSE(vs::glob_match("a?c", "ac"));
  EXPECT_TRUE(vs::glob_match("*table*", "jog-world-table.slow.clean"));
  EXPECT_FALSE(vs::glob_match("", "x"));
}
