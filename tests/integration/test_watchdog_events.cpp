// vigil-watchdog's event lines, exit summary, counts by cause and the frozen-controller alarm,
// with a real controller over real DDS on loopback. Domains 120..129 (docs/link.md).
#include <gtest/gtest.h>

#include <string>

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
  const fs::path creport = scratch("ev_c.json"), clog = scratch("ev_c.log"), wreport = scratch("ev_w.json"),
                 wlog = scratch("ev_w.log"), events = scratch("ev_w_events.txt");
  Process c(bin("vigil-controller"),
            {"--domain", std::to_string(domain), "--duration", "2.0", "--rt-priority", "0", "--report", creport.string()},
            clog);
  ASSERT_TRUE(wait_for_state(domain)) << slurp(clog);
  Process w(bin("vigil-watchdog"),
            {"--domain", std::to_string(domain), "--duration", "3.5", "--rt-priority", "0", "--quiet", "--report",
             wreport.string(), "--events", events.string(), "--frozen-after-ms", "250"},
            wlog);
  ASSERT_EQ(c.wait(std::chrono::seconds(15)), 0) << slurp(clog);
  ASSERT_EQ(w.wait(std::chrono::seconds(15)), 0) << slurp(wlog);
  const std::string log = slurp(wlog), ev = slurp(events);
  const auto wr = read_json(wreport);
  ASSERT_TRUE(wr.contains("frozen_controller_alarms")) << log;
  EXPECT_EQ(wr["frozen_controller_alarms"].get<int>(), 1) << log;
  EXPECT_DOUBLE_EQ(wr["frozen_after_ms"].get<double>(), 250.0);
  EXPECT_EQ(count_of(ev, " frozen or lost controller: no new state for"), 1u) << ev;
  EXPECT_EQ(count_of(log, "[vigil-watchdog] event "), count_of(ev, "\n")) << "the file has every event line";
  EXPECT_NE(log.find("[vigil-watchdog] summary: "), std::string::npos) << log;
  EXPECT_NE(log.find("frozen-controller alarms 1"), std::string::npos) << log;
  // Standstill at home: nothing to stop or slow for, and every cause is counted (as 0).
  for (const char* key : {"stops_by_cause", "slowdowns_by_cause"}) {
    ASSERT_TRUE(wr[key].is_object()) << key;
    for (const char* cause : {"predicted_violation", "unproven_within_budget", "query_failed", "link_fault"})
      EXPECT_EQ(wr[key][cause].get<int>(), 0) << key << " " << cause;
  }
  EXPECT_TRUE(wr["decisions"].is_array());
  EXPECT_EQ(wr["decisions"].size(), 0u);
  EXPECT_TRUE(wr.contains("samples_over_period"));
  EXPECT_GT(wr["sample_ms_max"].get<double>(), 0.0);
  EXPECT_EQ(wr["event_lines"].get<std::uint64_t>(), count_of(ev, "\n"));
}

// The watchdog's own timing (wake-up lateness, processing time) and real-time set-up in the
// report and on the exit summary, and the frozen-controller alarm on the live status line
// (without --quiet). --rt-priority 0 as in the other tests (no SCHED_FIFO processes of parallel
// tests on the shared machine): the "not requested" line. Domain 130.
TEST(WatchdogEvents, TimingReportAndFrozenOnTheStatusLine) {
  const int domain = 130;
  const fs::path creport = scratch("tm_c.json"), clog = scratch("tm_c.log"), wreport = scratch("tm_w.json"),
                 wlog = scratch("tm_w.log");
  Process c(bin("vigil-controller"),
            {"--domain", std::to_string(domain), "--duration", "1.5", "--rt-priority", "0", "--report", creport.string()},
            clog);
  ASSERT_TRUE(wait_for_state(domain)) << slurp(clog);
  Process w(bin("vigil-watchdog"),
            {"--domain", std::to_string(domain), "--duration", "3.0", "--rt-priority", "0", "--report", wreport.string(),
             "--status-interval", "0.1", "--frozen-after-ms", "250"},
            wlog);
  ASSERT_EQ(c.wait(std::chrono::seconds(15)), 0) << slurp(clog);
  ASSERT_EQ(w.wait(std::chrono::seconds(15)), 0) << slurp(wlog);
  const std::string log = slurp(wlog);
  const auto wr = read_json(wreport);
  EXPECT_NE(log.find("FROZEN: no state for"), std::string::npos) << log;
  EXPECT_NE(log.find("real-time scheduling not requested (--rt-priority 0)"), std::string::npos) << log;
  EXPECT_NE(log.find("[vigil-watchdog] timing: default scheduler; wake-up late p50 "), std::string::npos) << log;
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
            {"--domain", "121", "--duration", "0.5", "--rt-priority", "0", "--quiet", "--events", "/nonexistent-dir/e.txt"},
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
