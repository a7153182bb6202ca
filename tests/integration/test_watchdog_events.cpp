// vigil-watchdog's event lines, exit summary, counts by cause and the frozen-controller alarm,
// with a real controller over real DDS on loopback. Domains 120..129 and 143 (docs/link.md).
#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "process.hpp"

using namespace vigil::test;

namespace {

std::size_t count_of(const std::string& hay, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t p = hay.find(needle); p != std::string::npos; p = hay.find(needle, p + 1)) ++n;
  return n;
}

// The controller stops publishing (it exits) while the watchdog runs on: the watchdog says so
// (an event line, also with --quiet, and in --events FILE), counts one alarm, and its exit
// summary and report give every count by cause.
TEST(WatchdogEvents, FrozenControllerAlarmEventLinesAndSummaryWithQuiet) {
  const int domain = 120;
  const fs::path creport = scratch("ev_c.json"), clog = scratch("ev_c.log"),
                 wreport = scratch("ev_w.json"), wlog = scratch("ev_w.log"),
                 events = scratch("ev_w_events.txt");
  Process c(bin("vigil-controller"), controller_args(domain, 2.0, creport), clog);
  ASSERT_TRUE(wait_for_state(domain)) << slurp(clog);
  Process w(bin("vigil-watchdog"),
            watchdog_args(domain, 3.5, wreport,
                          {"--events", events.string(), "--frozen-after-ms", "250"}),
            wlog);
  ASSERT_EQ(c.wait(std::chrono::seconds(15)), 0) << slurp(clog);
  ASSERT_EQ(w.wait(std::chrono::seconds(15)), 0) << slurp(wlog);
  const std::string log = slurp(wlog), ev = slurp(events);
  const auto wr = read_json(wreport);
  ASSERT_TRUE(wr.contains("frozen_controller_alarms")) << log;
  EXPECT_EQ(wr["frozen_controller_alarms"].get<int>(), 1) << log;
  EXPECT_DOUBLE_EQ(wr["frozen_after_ms"].get<double>(), 250.0);
  EXPECT_EQ(count_of(ev, " frozen or lost controller: no new state for"), 1u) << ev;
  EXPECT_EQ(count_of(log, "[vigil-watchdog] event "), count_of(ev, "\n"))
      << "the file has every event line";
  EXPECT_NE(log.find("[vigil-watchdog] summary: "), std::string::npos) << log;
  EXPECT_NE(log.find("frozen-controller alarms 1"), std::string::npos) << log;
  // Standstill at home: nothing to stop or slow for, and every cause is counted (as 0).
  for (const char* key : {"stops_by_cause", "slowdowns_by_cause"}) {
    ASSERT_TRUE(wr[key].is_object()) << key;
    for (const char* cause :
         {"predicted_violation", "unproven_within_budget", "query_failed", "link_fault"})
      EXPECT_EQ(wr[key][cause].get<int>(), 0) << key << " " << cause;
  }
  EXPECT_TRUE(wr["decisions"].is_array());
  EXPECT_EQ(wr["decisions"].size(), 0u);
  EXPECT_TRUE(wr.contains("samples_over_period"));
  EXPECT_GT(wr["sample_ms_max"].get<double>(), 0.0);
  EXPECT_EQ(wr["event_lines"].get<std::uint64_t>(), count_of(ev, "\n"));
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// The e-stop and slow-down lines of a real stop (docs/tools/vigil-watchdog.md, "Event lines"):
// the side scan whose wrong part size brings the probe onto the upper arm, run by the scenario
// runner as the battery runs it; its watchdog-events.txt is parsed field by field.
TEST(WatchdogEvents, EStopAndSlowDownLinesCarryTimePairClearancesAndHorizon) {
  const fs::path out = scratch("ev_scenario");
  fs::remove_all(out);
  const std::string name = "auto-part-too-big.medium.clean";
  Process run(bin("vigil-scenario"),
              {"run", name, "--no-baseline", "--domain", "143", "--out", out.string()},
              scratch("ev_scenario.log"));
  const int code = run.wait(std::chrono::seconds(120));
  const fs::path dir = out / name / "with";
  ASSERT_TRUE(fs::exists(dir / "watchdog-events.txt")) << "exit " << code << "\n"
                                                       << slurp(scratch("ev_scenario.log"));
  const std::string ev = slurp(dir / "watchdog-events.txt"), log = slurp(dir / "watchdog.log");
  const auto report = read_json(dir / "watchdog.json");

  // t=CONTROLLER_S (pc WATCHDOG_S) KIND WHAT pair "A <-> B" now MM predicted MM d_low MM horizon S
  // queries N
  const std::string pair_fields =
      R"re( pair "([^"]+ <-> [^"]+)" now (-?[0-9]+\.[0-9]) mm predicted >= (-?[0-9]+\.[0-9]) mm d_low ([0-9]+\.[0-9]) mm)re"
      R"re( horizon ([0-9]+\.[0-9]{3}) s queries ([0-9]+))re";
  const std::string causes = "(predicted_violation|unproven_within_budget|query_failed)";
  const std::regex estop("^t=([0-9]+\\.[0-9]{3})s \\(pc ([0-9]+\\.[0-9]{3})s\\) e-stop cause " +
                         causes + pair_fields + "$");
  const std::regex slow(
      "^t=([0-9]+\\.[0-9]{3})s \\(pc ([0-9]+\\.[0-9]{3})s\\) slow-down to ([0-9]+) % cause " +
      causes + pair_fields + "$");
  const std::regex any_time("^t=([0-9]+\\.[0-9]{3})s \\(pc [0-9]+\\.[0-9]{3}s\\) ");
  std::size_t estops = 0, slowdowns = 0;
  double last_t = -1.0, estop_t = -1.0;
  bool latched_after_estop = false;
  for (const std::string& l : lines_of(ev)) {
    std::smatch m;
    if (std::regex_search(l, m, any_time)) {
      const double t = std::stod(m[1]);
      EXPECT_GE(t, last_t) << "controller times go back: " << l;
      last_t = t;
    }
    if (l.find(" e-stop ") != std::string::npos) {
      ASSERT_TRUE(std::regex_match(l, m, estop)) << "e-stop line out of format: " << l;
      ++estops;
      estop_t = std::stod(m[1]);
      const std::string cause = m[3];
      const double now = std::stod(m[5]), predicted = std::stod(m[6]), d_low = std::stod(m[7]);
      const double horizon = std::stod(m[8]);
      EXPECT_GT(horizon, 0.0) << l;
      EXPECT_LT(horizon, 5.0) << l;
      EXPECT_GT(std::stoi(m[9]), 0) << "an e-stop without a query: " << l;
      if (cause == "predicted_violation") {
        EXPECT_LE(predicted, d_low + 0.05) << "a predicted violation above d_low: " << l;
        EXPECT_LE(predicted, now + 0.05) << "the prediction is above the clearance now: " << l;
      }
      EXPECT_NE(m[4].str().find("probe/"), std::string::npos) << "not the probe's pair: " << l;
    } else if (l.find(" slow-down ") != std::string::npos) {
      ASSERT_TRUE(std::regex_match(l, m, slow)) << "slow-down line out of format: " << l;
      ++slowdowns;
      const int pct = std::stoi(m[3]);
      EXPECT_GE(pct, 0) << l;
      EXPECT_LT(pct, 100) << "a slow-down to full speed: " << l;
      if (m[4] == "predicted_violation") {
        EXPECT_LE(std::stod(m[7]), std::stod(m[8]) + 0.05)
            << "a predicted violation above d_low: " << l;
      }
    } else if (estop_t >= 0.0 &&
               l.find(" latched controller stop reason estop_host") != std::string::npos) {
      latched_after_estop = true;
    }
  }
  EXPECT_EQ(estops, 1u) << ev;
  EXPECT_GE(slowdowns, 1u) << ev;
  EXPECT_TRUE(latched_after_estop) << "no latched line after the e-stop:\n" << ev;
  // The report counts the same e-stop, and stderr has every line of the file, prefixed.
  std::uint64_t stops = 0;
  for (const auto& [cause, n] : report["stops_by_cause"].items()) stops += n.get<std::uint64_t>();
  EXPECT_EQ(stops, estops) << report["stops_by_cause"].dump();
  for (const std::string& l : lines_of(ev)) {
    EXPECT_NE(log.find("[vigil-watchdog] event " + l), std::string::npos) << "not on stderr: " << l;
  }
}

// The watchdog's own timing (wake-up lateness, processing time) and real-time set-up in the
// report and on the exit summary, and the frozen-controller alarm on the live status line
// (without --quiet). --rt-priority 0 as in the other tests (no SCHED_FIFO processes of parallel
// tests on the shared machine): the "not requested" line. Domain 130.
TEST(WatchdogEvents, TimingReportAndFrozenOnTheStatusLine) {
  const int domain = 130;
  const fs::path creport = scratch("tm_c.json"), clog = scratch("tm_c.log"),
                 wreport = scratch("tm_w.json"), wlog = scratch("tm_w.log");
  Process c(bin("vigil-controller"), controller_args(domain, 1.5, creport), clog);
  ASSERT_TRUE(wait_for_state(domain)) << slurp(clog);
  Process w(bin("vigil-watchdog"),
            {"--domain", std::to_string(domain), "--duration", "3.0", "--rt-priority", "0",
             "--report", wreport.string(), "--status-interval", "0.1", "--frozen-after-ms", "250"},
            wlog);
  ASSERT_EQ(c.wait(std::chrono::seconds(15)), 0) << slurp(clog);
  ASSERT_EQ(w.wait(std::chrono::seconds(15)), 0) << slurp(wlog);
  const std::string log = slurp(wlog);
  const auto wr = read_json(wreport);
  EXPECT_NE(log.find("FROZEN: no state for"), std::string::npos) << log;
  EXPECT_NE(log.find("real-time scheduling not requested (--rt-priority 0)"), std::string::npos)
      << log;
  EXPECT_NE(log.find("[vigil-watchdog] timing: default scheduler; wake-up late p50 "),
            std::string::npos)
      << log;
  ASSERT_TRUE(wr.contains("rt")) << log;
  EXPECT_FALSE(wr["rt"]["sched_fifo"].get<bool>());
  EXPECT_FALSE(wr["rt"]["memory_locked"].get<bool>());
  ASSERT_TRUE(wr.contains("timing_us")) << log;
  const auto n = wr["states_received"].get<std::uint64_t>();
  EXPECT_GT(n, 10u);
  for (const char* k : {"wake_late", "processing"}) {
    const auto& t = wr["timing_us"][k];
    EXPECT_EQ(t["count"].get<std::uint64_t>(), n) << k << ": one per accepted state";
    EXPECT_LE(t["p50"].get<double>(), t["p99"].get<double>()) << k;
    EXPECT_LE(t["p99"].get<double>(), t["max"].get<double>()) << k;
  }
  EXPECT_GT(wr["timing_us"]["processing"]["max"].get<double>(), 0.0);
  EXPECT_EQ(wr["frozen_controller_alarms"].get<int>(), 1) << log;
  ASSERT_TRUE(wr.contains("horizon")) << log;
  EXPECT_EQ(wr["horizon"]["capped_samples"].get<int>(), 0);  // a clean loopback link
  EXPECT_EQ(wr["acks_missed"].get<int>(), 0);
}

TEST(WatchdogEvents, UnwritableEventsFileIsAnErrorNamingIt) {
  const fs::path wlog = scratch("ev_bad_w.log");
  Process w(bin("vigil-watchdog"),
            {"--domain", "121", "--duration", "0.5", "--rt-priority", "0", "--quiet", "--events",
             "/nonexistent-dir/e.txt"},
            wlog);
  EXPECT_EQ(w.wait(std::chrono::seconds(15)), 1);
  EXPECT_NE(slurp(wlog).find("/nonexistent-dir/e.txt"), std::string::npos) << slurp(wlog);
}

TEST(WatchdogEvents, FrozenAfterOutOfRangeIsABadOption) {
  const fs::path wlog = scratch("ev_opt_w.log");
  Process w(bin("vigil-watchdog"), {"--frozen-after-ms", "0"}, wlog);
  EXPECT_EQ(w.wait(std::chrono::seconds(15)), 2);
  EXPECT_NE(slurp(wlog).find("--frozen-after-ms"), std::string::npos) << slurp(wlog);
}

}  // namespace
