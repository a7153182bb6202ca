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
    ::testing::Values(BadCase{"program: p.prog\nexpect: {danger: true}\nspeeed: 3\n", "unknown key 'speeed'", 3},
                      BadCase{"program: p.prog\n", "missing 'expect'", 1},
                      BadCase{"program: p.prog\nexpect: {}\n", "danger", 2},
                      BadCase{"program: p.prog\nexpect: {danger: maybe}\n", "true or false", 2},
                      BadCase{"program: nothere.prog\nexpect: {danger: true}\n", "does not exist", 1},
                      BadCase{"program: p.prog\nspeed: 150\nexpect: {danger: true}\n", "out of range", 2},
                      BadCase{"program: p.prog\nduration_s: abc\nexpect: {danger: true}\n", "must be a number", 2},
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
                      BadCase{"name: bad name\nprogram: p.prog\nexpect: {danger: true}\n", "may only hold", 1}));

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
