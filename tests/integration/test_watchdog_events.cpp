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
