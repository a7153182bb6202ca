// The runner's orchestration, against stand-in executables (tests/harness/fake-bin): command
// lines, watchdog shutdown, faults, timeouts and shared baselines. No DDS involved.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <sstream>

#include "test_util.hpp"
#include "vigil/scenario/runner.hpp"
#include "vigil/test/source_dir.hpp"

namespace vs = vigil::scenario;
using vs::testing::slurp;
using vs::testing::TempDir;

namespace {

const std::filesystem::path kFakeBin = vigil::test::source_dir() / "tests/harness/fake-bin";

vs::RunnerOptions options(const TempDir& d) {
  vs::RunnerOptions o;
  o.bin_dir = kFakeBin;
  o.out_dir = d.path() / "out";
  o.domain_base = 7;
  o.slack_s = 10.0;
  o.watchdog_grace_s = 1.0;
  return o;
}

std::vector<vs::Scenario> load(const TempDir& d, const std::string& yaml,
                               const std::string& program) {
  d.write("p.prog", program);
  auto r = vs::load_scenario_file(d.write("s.yaml", yaml));
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? *r : std::vector<vs::Scenario>{};
}

bool pid_alive(const std::filesystem::path& pid_file) {
  const std::string s = slurp(pid_file);
  if (s.empty()) return false;
  return ::kill(std::atoi(s.c_str()), 0) == 0;
}

}  // namespace

TEST(RunnerFake, BaselineRunsInVirtualTimeWithTheRenderedProgram) {
  TempDir d;
  auto s = load(d, "program: p.prog\nspeed: 40\nduration_s: 1\nexpect: {danger: true}\n",
                "SPEED {{speed_pct}}\nCOLLIDE\n");
  ASSERT_EQ(s.size(), 1u);
  const auto o = options(d);
  auto r = vs::run_without_watchdog(s[0], o, d.path() / "base");
  ASSERT_TRUE(r.ran) << r.failure;
  EXPECT_EQ(r.controller.contacts, 5u);
  EXPECT_EQ(slurp(d.path() / "base/program.prog"), "SPEED 40\nCOLLIDE\n");
  const std::string args = slurp(d.path() / "base/controller-args.txt");
  EXPECT_NE(args.find("--virtual-time"), std::string::npos) << args;
  EXPECT_EQ(args.find("--domain"), std::string::npos) << args;
  EXPECT_NE(args.find("--program " + (d.path() / "base/program.prog").string()), std::string::npos)
      << args;
  EXPECT_FALSE(vs::write_plot(s[0], r, "CONTACT").empty());
  EXPECT_NE(slurp(d.path() / "base/plot.svg").find("</svg>"), std::string::npos);
}

TEST(RunnerFake, WithWatchdogPassesDomainAndLinkAndStopsTheWatchdog) {
  TempDir d;
  auto s =
      load(d,
           "program: p.prog\nspeed: 100\nlink: delay50\nduration_s: 0.6\n"
           "faults: [{at_s: 0.1, kind: stop}, {at_s: 0.2, kind: cont}]\nexpect: {danger: false}\n",
           "SPEED {{speed_pct}}\n");
  ASSERT_EQ(s.size(), 1u);
  auto r = vs::run_with_watchdog(s[0], options(d), d.path() / "with", 9);
  ASSERT_TRUE(r.ran) << r.failure;
  const std::string cargs = slurp(d.path() / "with/controller-args.txt");
  const std::string wargs = slurp(d.path() / "with/watchdog-args.txt");
  EXPECT_NE(cargs.find("--domain 9"), std::string::npos) << cargs;
  EXPECT_EQ(cargs.find("--virtual-time"), std::string::npos) << cargs;
  EXPECT_EQ(cargs.find("--link-delay-ms"), std::string::npos) << cargs;  // watchdog side by default
  EXPECT_NE(wargs.find("--domain 9"), std::string::npos) << wargs;
  EXPECT_NE(wargs.find("--link-delay-ms 50"), std::string::npos) << wargs;
  // The watchdog's link is impaired: the harness build runs, not the product.
  EXPECT_EQ(slurp(d.path() / "with/watchdog-exe.txt"), "vigil-watchdog-impaired\n");
  EXPECT_NE(slurp(d.path() / "with/watchdog-events.txt").find("sigint"), std::string::npos);
  const std::string faults = slurp(d.path() / "with/faults.txt");
  EXPECT_NE(faults.find("stop"), std::string::npos);
  EXPECT_NE(faults.find("cont"), std::string::npos);
  EXPECT_TRUE(r.watchdog.present);
  EXPECT_EQ(r.watchdog.warnings, 1u);
  EXPECT_FALSE(pid_alive(d.path() / "with/watchdog.pid"));
  EXPECT_FALSE(pid_alive(d.path() / "with/controller.pid"));
  const auto j = vs::judge(s[0], &r, nullptr);
  EXPECT_EQ(j.verdict, vs::Verdict::Pass) << (j.reasons.empty() ? "" : j.reasons[0]);
}

TEST(RunnerFake, RestartFaultStartsASecondWatchdog) {
  TempDir d;
  auto s = load(d,
                "program: p.prog\nduration_s: 0.6\nfaults: [{at_s: 0.2, kind: restart}]\nexpect: "
                "{danger: false}\n",
                "x\n");
  auto r = vs::run_with_watchdog(s[0], options(d), d.path() / "with", 9);
  ASSERT_TRUE(r.ran) << r.failure;
  EXPECT_TRUE(std::filesystem::exists(d.path() / "with/watchdog-2.json"));
  // The first watchdog was killed (no report); the restarted one's report is read.
  EXPECT_FALSE(std::filesystem::exists(d.path() / "with/watchdog.json"));
  EXPECT_EQ(r.watchdog.warnings, 1u);
  EXPECT_NE(slurp(d.path() / "with/watchdog-args.txt").find("watchdog-2.json"), std::string::npos);
  // A clean link: both watchdogs are the product build.
  EXPECT_EQ(slurp(d.path() / "with/watchdog-exe.txt"), "vigil-watchdog\nvigil-watchdog\n");
}

TEST(RunnerFake, TheHarnessWatchdogRunsOnlyWhenItsLinkIsImpaired) {
  vs::Scenario s;
  EXPECT_STREQ(vs::watchdog_executable(s), "vigil-watchdog");
  s.link.loss = 0.2;
  EXPECT_STREQ(vs::watchdog_executable(s), "vigil-watchdog-impaired");  // watchdog side
  s.link.side = vs::LinkSide::Both;
  EXPECT_STREQ(vs::watchdog_executable(s), "vigil-watchdog-impaired");
  s.link.side = vs::LinkSide::Controller;
  EXPECT_STREQ(vs::watchdog_executable(s), "vigil-watchdog");
  s.watchdog_args = {"--quiet", "--link-seed", "3"};
  EXPECT_STREQ(vs::watchdog_executable(s), "vigil-watchdog-impaired");
  s.link = {};
  s.watchdog_args = {"--quiet"};
  EXPECT_STREQ(vs::watchdog_executable(s), "vigil-watchdog");
}

TEST(RunnerFake, AMissingHarnessWatchdogIsAClearFailure) {
  TempDir d;
  auto s =
      load(d, "program: p.prog\nduration_s: 0.5\nlink: blind\nexpect: {danger: false}\n", "x\n");
  ASSERT_EQ(s.size(), 1u);
  auto o = options(d);
  // A bin folder with the product executables only, as a package installs them.
  const auto bin = d.path() / "bin";
  std::filesystem::create_directories(bin);
  for (const char* exe : {"vigil-controller", "vigil-watchdog"})
    std::filesystem::create_symlink(kFakeBin / exe, bin / exe);
  o.bin_dir = bin;
  auto r = vs::run_with_watchdog(s[0], o, d.path() / "with", 9);
  EXPECT_FALSE(r.ran);
  EXPECT_NE(r.failure.find("vigil-watchdog-impaired: not found"), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("harness"), std::string::npos) << r.failure;
  EXPECT_FALSE(std::filesystem::exists(d.path() / "with/controller-args.txt"));
}

TEST(RunnerFake, HangingControllerIsKilledAfterTheDeadline) {
  TempDir d;
  auto s = load(d, "program: p.prog\nduration_s: 0.5\nexpect: {danger: false}\n", "x\n");
  auto o = options(d);
  o.slack_s = 0.5;
  ::setenv("FAKE_HANG", "1", 1);
  auto r = vs::run_with_watchdog(s[0], o, d.path() / "with", 9);
  ::unsetenv("FAKE_HANG");
  EXPECT_FALSE(r.ran);
  EXPECT_NE(r.failure.find("did not finish"), std::string::npos) << r.failure;
  EXPECT_FALSE(pid_alive(d.path() / "with/controller.pid"));
  EXPECT_FALSE(pid_alive(d.path() / "with/watchdog.pid"));
  EXPECT_EQ(vs::judge(s[0], &r, nullptr).verdict, vs::Verdict::Error);
}

TEST(RunnerFake, MissingBinaryIsAnError) {
  TempDir d;
  auto s = load(d, "program: p.prog\nduration_s: 0.5\nexpect: {danger: false}\n", "x\n");
  auto o = options(d);
  o.bin_dir = d.path() / "nowhere";
  auto r = vs::run_with_watchdog(s[0], o, d.path() / "with", 9);
  EXPECT_FALSE(r.ran);
  EXPECT_NE(r.failure.find("vigil-watchdog"), std::string::npos) << r.failure;
}

TEST(RunnerFake, BatterySharesBaselinesAcrossLinkProfiles) {
  TempDir d;
  auto s =
      load(d, "program: p.prog\nduration_s: 0.5\nlinks: [clean, delay50]\nexpect: {danger: true}\n",
           "COLLIDE\n");
  ASSERT_EQ(s.size(), 2u);
  std::size_t callbacks = 0;
  vs::BatteryOptions b;
  b.on_result = [&](const vs::ScenarioResult&, std::size_t, std::size_t) { ++callbacks; };
  const auto results = vs::run_battery(s, options(d), b);
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(callbacks, 2u);
  EXPECT_EQ(results[0].without.dir, results[1].without.dir);
  EXPECT_FALSE(std::filesystem::exists(d.path() / "out" / s[1].name / "without"));
  for (const auto& r : results) {
    EXPECT_EQ(r.judgement.verdict, vs::Verdict::Pass) << vs::verdict_line(r);
    EXPECT_EQ(r.without.controller.contacts, 5u);
    EXPECT_EQ(r.with.controller.contacts, 0u);
    EXPECT_TRUE(std::filesystem::exists(r.with.dir / "plot.svg"));
  }
  const auto j = vs::summary_json(results, 1.0, "t");
  EXPECT_EQ(j["scenarios_with_contacts_without_watchdog"], 2);
  EXPECT_EQ(j["contacts_with_watchdog"], 0);
}

TEST(RunnerFake, StartPoseGoesIntoACopyOfTheParams) {
  TempDir d;
  d.write("base.yaml", "controller:\n  cycle_ms: 16\nheartbeat:\n  late_ms: 100\n");
  auto s =
      load(d,
           "program: p.prog\nparams: base.yaml\ninitial_joints_deg: [10, -90, 180, 0, 90, 0, 45]\n"
           "expect: {danger: false}\n",
           "x\n");
  ASSERT_EQ(s.size(), 1u);
  ASSERT_EQ(s[0].initial_joints_deg.size(), 7u);
  auto p = vs::instantiate_params(s[0], d.path());
  ASSERT_TRUE(p.ok()) << p.error().message;
  const std::string text = slurp(*p);
  EXPECT_NE(text.find("cycle_ms: 16"), std::string::npos) << text;
  EXPECT_NE(text.find("late_ms: 100"), std::string::npos) << text;
  EXPECT_NE(text.find("initial_joints_deg: [10, -90, 180, 0, 90, 0, 45]"), std::string::npos)
      << text;
  const auto o = options(d);
  auto r = vs::run_without_watchdog(s[0], o, d.path() / "base");
  ASSERT_TRUE(r.ran) << r.failure;
  EXPECT_NE(slurp(d.path() / "base/controller-args.txt")
                .find("--params " + (d.path() / "base/params.yaml").string()),
            std::string::npos);
  // Without a start pose the scenario's own params file is passed through unchanged.
  auto plain = load(d, "program: p.prog\nparams: base.yaml\nexpect: {danger: false}\n", "x\n");
  EXPECT_EQ(*vs::instantiate_params(plain[0], d.path()), d.path() / "base.yaml");
}

TEST(RunnerFake, LoadProcessesRunBesideBothExecutablesAndAreReaped) {
  TempDir d;
  auto s =
      load(d, "program: p.prog\nduration_s: 0.5\nload: 1\nlink: blind\nexpect: {danger: false}\n",
           "x\n");
  ASSERT_EQ(s.size(), 1u);
  auto o = options(d);
  o.load = 2;  // --load: at least 2, more than the scenario's 1
  auto r = vs::run_with_watchdog(s[0], o, d.path() / "with", 9);
  ASSERT_TRUE(r.ran) << r.failure;
  EXPECT_EQ(r.load_processes, 2);
  std::istringstream seen(slurp(d.path() / "with/busy-pids.txt"));
  std::vector<pid_t> pids;
  pid_t pid = 0;
  std::string state;
  while (seen >> pid >> state) {
    pids.push_back(pid);
    EXPECT_NE(state, "T") << pid;  // spinning, not stopped
  }
  ASSERT_EQ(pids.size(), 2u) << slurp(d.path() / "with/busy-pids.txt");
  for (const pid_t p : pids)
    EXPECT_NE(::kill(p, 0), 0) << "busy process " << p << " outlived the run";
  const std::string commands = slurp(d.path() / "with/commands.txt");
  EXPECT_NE(commands.find("# load: 2 busy processes"), std::string::npos) << commands;
  EXPECT_NE(commands.find("# load processes (this run's pids): " + std::to_string(pids[0])),
            std::string::npos)
      << commands;
  // The blind profile: loss on the watchdog's receive side only.
  EXPECT_NE(slurp(d.path() / "with/watchdog-args.txt").find("--link-loss rx:0.95"),
            std::string::npos);
  const auto j = vs::summary_json({vs::ScenarioResult{s[0], true, false, r, {}, {}}}, 1.0, "t");
  EXPECT_EQ(j["rows"][0]["with_watchdog"]["load_processes"], 2);
  EXPECT_EQ(j["rows"][0]["load"], 1);
  EXPECT_EQ(j["rows"][0]["link_direction"], "rx");
  const std::string md =
      vs::summary_markdown({vs::ScenarioResult{s[0], true, false, r, {}, {}}}, 1.0, "t");
  EXPECT_NE(md.find("| blind, load 2 |"), std::string::npos) << md;
  // The baseline never runs under load.
  auto base = vs::run_without_watchdog(s[0], o, d.path() / "base");
  ASSERT_TRUE(base.ran) << base.failure;
  EXPECT_EQ(base.load_processes, 0);
  EXPECT_EQ(slurp(d.path() / "base/busy-pids.txt"), "");
}

TEST(RunnerFake, ControllerFaultsPauseAndResumeTheController) {
  TempDir d;
  auto s = load(d,
                "program: p.prog\nduration_s: 0.6\nlink: bursty\n"
                "faults: [{at_s: 0.1, kind: stop, target: controller}, {at_s: 0.3, kind: cont, "
                "target: controller}]\n"
                "expect: {danger: false}\n",
                "x\n");
  ASSERT_EQ(s.size(), 1u);
  auto r = vs::run_with_watchdog(s[0], options(d), d.path() / "with", 9);
  ASSERT_TRUE(r.ran) << r.failure;
  const std::string faults = slurp(d.path() / "with/faults.txt");
  EXPECT_NE(faults.find("stop controller"), std::string::npos) << faults;
  EXPECT_NE(faults.find("cont controller"), std::string::npos) << faults;
  EXPECT_NE(slurp(d.path() / "with/commands.txt").find("s: stop the controller"),
            std::string::npos);
  // The watchdog was left alone: it ended on SIGINT and wrote its report.
  EXPECT_TRUE(r.watchdog.present);
  EXPECT_NE(slurp(d.path() / "with/watchdog-events.txt").find("sigint"), std::string::npos);
  const std::string wargs = slurp(d.path() / "with/watchdog-args.txt");
  EXPECT_NE(wargs.find("--link-loss 0.2 --link-burst 4"), std::string::npos) << wargs;
}

TEST(RunnerFake, ResumedFrozenAlarmsAreCountedFromTheEventFile) {
  TempDir d;
  vs::RunOutcome r;
  r.dir = d.path();
  vs::read_trace_facts(r);
  EXPECT_FALSE(r.frozen_resumed.has_value());  // no event file: unknown, not 0
  d.write("watchdog-events.txt",
          "pc 0.900s frozen no new state for 0.146 s (last seq 20)\n"
          "pc 2.812s resumed new state seq 21 after 1.950 s without one\n"
          "pc 6.500s frozen no new state for 0.146 s (last seq 180)\n");
  vs::read_trace_facts(r);
  EXPECT_EQ(r.frozen_resumed, 1u);
}
