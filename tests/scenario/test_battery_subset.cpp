// End to end: a small subset of the shipped battery with both real processes over DDS.
// With the watchdog there is no contact; without it the dangerous jog hits; the
// collision-free program runs to its end at full speed with no stop and no slow-down.
// DDS domains 180..181 and 135 (docs/link.md lists the domain of every test).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "vigil/scenario/runner.hpp"
#include "vigil/scenario/scenario.hpp"

namespace vs = vigil::scenario;

namespace {

std::filesystem::path bin_dir() {
  const char* b = std::getenv("VIGIL_BIN_DIR");
  return b != nullptr ? b : "bin";
}

vs::Scenario one(const std::string& name) {
  auto r = vs::resolve(name, vs::default_battery_dir());
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  EXPECT_EQ(r.ok() ? r->size() : 0u, 1u) << name;
  return r.ok() && !r->empty() ? r->front() : vs::Scenario{};
}

vs::ScenarioResult run(const vs::Scenario& s, int domain) {
  vs::RunnerOptions o;
  o.bin_dir = bin_dir();
  o.out_dir = std::filesystem::temp_directory_path() /
              ("vigil-scenario-test-" + std::to_string(::getpid()));
  o.domain_base = domain;  // distinct from every other test's domains
  o.domain_count = 1;
  auto results = vs::run_battery({s}, o, vs::BatteryOptions{});
  EXPECT_EQ(results.size(), 1u);
  return results.empty() ? vs::ScenarioResult{} : results.front();
}

bool have_binaries() {
  return std::filesystem::exists(bin_dir() / "vigil-controller") &&
         std::filesystem::exists(bin_dir() / "vigil-watchdog") &&
         std::filesystem::exists(bin_dir() / "vigil-watchdog-impaired");
}

}  // namespace

TEST(ScenarioBattery, ShippedBatteryLoads) {
  auto all = vs::load_battery(vs::default_battery_dir());
  ASSERT_TRUE(all.ok()) << all.error().message;
  // The counts of docs/scenarios.md, "What the battery covers".
  const std::vector<std::string> families{"blind-", "bursty-", "frozen-controller-", "load-"};
  std::map<std::string, std::pair<std::size_t, std::size_t>> count;  // prefix -> (dangerous, safe)
  for (const auto& s : *all) {
    std::string family = "base";
    for (const auto& f : families)
      if (s.base_name.rfind(f, 0) == 0) family = f;
    (s.danger ? count[family].first : count[family].second)++;
  }
  EXPECT_EQ(all->size(), 223u);
  EXPECT_EQ(count["base"],
            (std::pair<std::size_t, std::size_t>{182, 8}));  // 15 bases x 12, 2 faults; 2 x 4 safe
  EXPECT_EQ(count["blind-"], (std::pair<std::size_t, std::size_t>{8, 0}));
  EXPECT_EQ(count["bursty-"], (std::pair<std::size_t, std::size_t>{12, 0}));
  EXPECT_EQ(count["frozen-controller-"], (std::pair<std::size_t, std::size_t>{4, 0}));
  EXPECT_EQ(count["load-"], (std::pair<std::size_t, std::size_t>{5, 4}));
}

TEST(ScenarioBattery, FamiliesReplayTheirBaseUnderOneNewCondition) {
  auto all = vs::load_battery(vs::default_battery_dir());
  ASSERT_TRUE(all.ok()) << all.error().message;
  std::map<std::string, const vs::Scenario*> bases;
  for (const auto& s : *all) bases.emplace(s.base_name, &s);
  std::size_t checked = 0;
  for (const auto& s : *all) {
    for (const std::string prefix : {"blind-", "bursty-", "frozen-controller-", "load-"}) {
      if (s.base_name.rfind(prefix, 0) != 0) continue;
      const auto it = bases.find(s.base_name.substr(prefix.size()));
      ASSERT_NE(it, bases.end()) << s.name << ": no base " << s.base_name.substr(prefix.size());
      const vs::Scenario& b = *it->second;
      EXPECT_EQ(s.danger, b.danger) << s.name;
      EXPECT_EQ(s.input_template, b.input_template) << s.name;
      EXPECT_EQ(s.initial_joints_deg, b.initial_joints_deg) << s.name;
      if (prefix == "frozen-controller-") {
        EXPECT_EQ(s.duration_s, 8.0) << s.name;  // the controller's time stands still for 2 s
      } else {
        EXPECT_EQ(s.duration_s, b.duration_s) << s.name;
        EXPECT_EQ(s.speed_pct, 100.0) << s.name;
      }
      if (prefix == "blind-") {
        EXPECT_EQ(s.link.direction, vs::LinkDirection::Rx) << s.name;
        EXPECT_GE(s.link.loss, 0.9) << s.name;
      }
      if (prefix == "bursty-") {
        EXPECT_GE(s.link.burst, 3.0) << s.name;
        EXPECT_LE(s.link.burst, 8.0) << s.name;
        EXPECT_GE(s.link.loss, 0.1) << s.name;
        EXPECT_LE(s.link.loss, 0.3) << s.name;
      }
      if (prefix == "frozen-controller-") {
        EXPECT_TRUE(s.expect_frozen_alarm) << s.name;
        ASSERT_EQ(s.faults.size(), 2u) << s.name;
        EXPECT_EQ(s.faults[0].target, vs::FaultTarget::Controller);
        EXPECT_NEAR(s.faults[1].at_s - s.faults[0].at_s, 2.0, 1e-9) << s.name;
      }
      if (prefix == "load-") {
        EXPECT_EQ(s.load, 2) << s.name;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 33u);
}

TEST(ScenarioBattery, DangerousJogIsStoppedByTheWatchdog) {
  if (!have_binaries()) GTEST_SKIP() << "vigil-controller / vigil-watchdog not built";
  const auto r = run(one("jog-joint-table.full.clean"), 180);
  ASSERT_TRUE(r.has_with && r.has_without);
  ASSERT_TRUE(r.without.ran) << r.without.failure;
  ASSERT_TRUE(r.with.ran) << r.with.failure;
  EXPECT_GT(r.without.controller.contacts.value_or(0), 0u) << vs::verdict_line(r);
  EXPECT_EQ(r.with.controller.contacts.value_or(1), 0u) << vs::verdict_line(r);
  EXPECT_GT(r.with.watchdog.estops.value_or(0) + r.with.watchdog.warnings.value_or(0), 0u);
  EXPECT_EQ(r.judgement.verdict, vs::Verdict::Pass) << vs::verdict_line(r);
  EXPECT_TRUE(std::filesystem::exists(r.with.dir / "plot.svg"));
}

TEST(ScenarioBattery, CollisionFreeProgramRunsAtFullSpeed) {
  if (!have_binaries()) GTEST_SKIP() << "vigil-controller / vigil-watchdog not built";
  const auto r = run(one("scan-ok.full.clean"), 181);
  ASSERT_TRUE(r.with.ran) << r.with.failure;
  ASSERT_TRUE(r.without.ran) << r.without.failure;
  EXPECT_EQ(r.without.controller.contacts.value_or(1), 0u);
  EXPECT_EQ(r.with.controller.contacts.value_or(1), 0u);
  EXPECT_EQ(r.with.controller.program_completed, true);
  EXPECT_EQ(r.with.watchdog.estops.value_or(1), 0u);
  EXPECT_EQ(r.with.watchdog.speed_requests.value_or(1), 0u);
  EXPECT_GE(r.with.controller.monitor_speed_min.value_or(0.0), 99.9);
  EXPECT_EQ(r.judgement.false_stops, 0u);
  EXPECT_EQ(r.judgement.verdict, vs::Verdict::Pass) << vs::verdict_line(r);
}

namespace {

/// Processes named vigil-busy whose parent is this test (the runner's load processes).
std::size_t busy_children() {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    std::ifstream in(e.path() / "stat");
    std::string line;
    if (!std::getline(in, line) || line.find("(vigil-busy)") == std::string::npos) continue;
    const auto close = line.rfind(')');
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    long ppid = 0;
    if (rest >> state >> ppid && ppid == ::getpid() && state != 'Z') ++n;
  }
  return n;
}

}  // namespace

TEST(ScenarioBattery, CollisionFreeProgramUnderTwoBusyProcesses) {
  if (!have_binaries()) GTEST_SKIP() << "vigil-controller / vigil-watchdog not built";
  const auto r = run(one("load-scan-ok.full.clean"), 135);
  ASSERT_TRUE(r.with.ran) << r.with.failure;
  EXPECT_EQ(r.with.load_processes, 2);
  EXPECT_EQ(busy_children(), 0u) << "load processes outlived the run";
  EXPECT_EQ(r.with.controller.contacts.value_or(1), 0u);
  EXPECT_EQ(r.with.controller.program_completed, true);
  EXPECT_EQ(r.judgement.false_stops, 0u) << vs::verdict_line(r);
  EXPECT_EQ(r.judgement.verdict, vs::Verdict::Pass) << vs::verdict_line(r);
}
