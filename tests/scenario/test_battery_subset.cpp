// End to end: a small subset of the shipped battery with both real processes over DDS.
// With the watchdog there is no contact; without it the dangerous jog hits; the
// collision-free program runs to its end at full speed with no stop and no slow-down.
// DDS domains 180..181 (docs/link.md lists the domain of every test).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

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
  o.out_dir = std::filesystem::temp_directory_path() / ("vigil-scenario-test-" + std::to_string(::getpid()));
  o.domain_base = domain;  // distinct from every other test's domains
  o.domain_count = 1;
  auto results = vs::run_battery({s}, o, vs::BatteryOptions{});
  EXPECT_EQ(results.size(), 1u);
  return results.empty() ? vs::ScenarioResult{} : results.front();
}

bool have_binaries() {
  return std::filesystem::exists(bin_dir() / "vigil-controller") && std::filesystem::exists(bin_dir() / "vigil-watchdog");
}

}  // namespace

TEST(ScenarioBattery, ShippedBatteryLoads) {
  auto all = vs::load_battery(vs::default_battery_dir());
  ASSERT_TRUE(all.ok()) << all.error().message;
  std::size_t dangerous = 0, safe = 0;
  for (const auto& s : *all) (s.danger ? dangerous : safe)++;
  EXPECT_GE(dangerous, 13u * 3u * 4u);  // 13 dangerous bases x 3 speeds x 4 link profiles at least
  EXPECT_GE(safe, 2u);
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
