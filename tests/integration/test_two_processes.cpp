// vigil-controller and vigil-watchdog as real processes over real DDS on loopback: counts,
// injected delay below and above "late" (the documented curve, docs/firmware.md), an outage,
// SIGKILL and restart, SIGSTOP/SIGCONT, duplicated / reordered / stale messages. A watchdog
// whose link is impaired (--link-*) is the harness build, vigil-watchdog-impaired.
// Each test: its own DDS domain (220..229), bounded durations, children always killed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "process.hpp"

using namespace vigil::test;

namespace {

// The reference cell's heartbeat parameters (common/cell/reference/params.yaml, documented in
// docs/firmware.md "Heartbeat supervision").
constexpr double kLateMs = 100.0, kLostMs = 300.0, kRampDownPerS = 4.0, kRampUpPerS = 1.0,
                 kCycleS = 0.016;
/// Documented bound (docs/link.md): last heartbeat to standstill <= late + 1/ramp_down + 100 ms
/// (the motion profile's last deceleration and the 16 ms quantisation of the age).
constexpr double kStandstillBoundMs = kLateMs + 1000.0 / kRampDownPerS + 100.0;

using Files = RunFiles;

/// Trace columns used here.
struct Cols {
  int t, scale, age, sup, moving, eff, stop, done;
  explicit Cols(const Trace& tr)
      : t(tr.col("time_s")),
        scale(tr.col("heartbeat_scale")),
        age(tr.col("heartbeat_age_ms")),
        sup(tr.col("supervision")),
        moving(tr.col("moving")),
        eff(tr.col("monitor_eff_pct")),
        stop(tr.col("stop_reason")),
        done(tr.col("instructions_done")) {}
  [[nodiscard]] bool ok() const {
    return t >= 0 && scale >= 0 && age >= 0 && sup >= 0 && moving >= 0 && eff >= 0;
  }
};

double curve_target(double age_ms, const std::string& sup) {
  if (sup == "ok") return 1.0;
  if (sup == "late") return std::clamp((kLostMs - age_ms) / (kLostMs - kLateMs), 0.0, 1.0);
  return 0.0;
}

/// First row at or after `from` where supervision is `sup`, or rows.size().
std::size_t find_sup(const Trace& tr, const Cols& c, const std::string& sup, std::size_t from = 0) {
  for (std::size_t i = from; i < tr.rows.size(); ++i) {
    if (tr.str(i, c.sup) == sup) return i;
  }
  return tr.rows.size();
}

/// Checks the scale ramps: never falls faster than ramp_down, never rises faster than ramp_up.
/// The first heartbeat (leaving "waiting", nothing has moved yet) may set the scale at once.
void expect_ramped(const Trace& tr, const Cols& c, std::size_t from, std::size_t to) {
  for (std::size_t i = std::max<std::size_t>(from, 1); i < to && i < tr.rows.size(); ++i) {
    if (tr.str(i - 1, c.sup) == "waiting") continue;
    const double d = tr.num(i, c.scale) - tr.num(i - 1, c.scale);
    EXPECT_LE(d, kRampUpPerS * kCycleS + 2e-4) << "row " << i << ": a step up";
    EXPECT_GE(d, -kRampDownPerS * kCycleS - 2e-4) << "row " << i << ": a step down";
  }
}

/// Standstill is reached after a loss and motion resumes after recovery.
struct LossAnalysis {
  std::size_t lost = 0, recovered = 0, moving_again = 0;
  bool moving_before_loss = false, standstill_in_loss = false, full_speed_again = false;
};
LossAnalysis analyse_loss(const Trace& tr, const Cols& c) {
  LossAnalysis a;
  // The first Ok row comes after the start-up ramp; look for a loss after it.
  const std::size_t ok = find_sup(tr, c, "ok");
  a.lost = find_sup(tr, c, "lost", ok);
  if (a.lost >= tr.rows.size()) return a;
  for (std::size_t i = a.lost > 40 ? a.lost - 40 : 0; i < a.lost; ++i) {
    a.moving_before_loss = a.moving_before_loss || tr.str(i, c.moving) == "1";
  }
  a.recovered = find_sup(tr, c, "ok", a.lost);
  for (std::size_t i = a.lost; i < a.recovered && i < tr.rows.size(); ++i) {
    a.standstill_in_loss = a.standstill_in_loss || tr.str(i, c.moving) == "0";
  }
  for (std::size_t i = a.recovered; i < tr.rows.size(); ++i) {
    if (!a.moving_again && tr.str(i, c.moving) == "1") a.moving_again = i;
    if (tr.num(i, c.scale) > 0.999) {
      a.full_speed_again = true;
      break;
    }
  }
  return a;
}

}  // namespace

TEST(TwoProcesses, StateAndHeartbeatsFlowBothWaysAndCountsMatchDurations) {
  Files f("flow");
  Process c(bin("vigil-controller"), controller_args(220, 5.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(220)) << slurp(f.clog);
  Process w(bin("vigil-watchdog"), watchdog_args(220, 4.0, f.wreport), f.wlog);
  ASSERT_EQ(w.wait(std::chrono::seconds(10)), 0) << slurp(f.wlog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  const auto cr = read_json(f.creport);
  const auto wr = read_json(f.wreport);
  ASSERT_TRUE(wr.contains("states_received")) << slurp(f.wlog);
  const double d = wr["duration_s"].get<double>();
  EXPECT_NEAR(d, 4.0, 0.05);
  // Heartbeats at the 32 ms state rate, for 4 s: 125, from the first state on (none before the
  // controller's cell fingerprint has been seen, docs/cell.md). A wake-up later than a whole
  // period (a loaded machine) skips one rather than sending a burst, hence the margin below.
  const auto hb_sent = wr["heartbeats_sent"].get<std::uint64_t>();
  EXPECT_GE(hb_sent, static_cast<std::uint64_t>((d - 0.6) / 0.032 * 0.95));
  EXPECT_LE(hb_sent, 126u);
  // States every 2 cycles; the first ones may go by before discovery completes.
  const auto states = wr["states_received"].get<std::uint64_t>();
  EXPECT_GE(states, static_cast<std::uint64_t>((d - 0.6) / 0.032));
  EXPECT_LE(states, static_cast<std::uint64_t>(d / 0.032) + 2);
  // Best effort, keep last 1: a state is only lost if the watchdog stalls a whole period.
  EXPECT_LE(wr["states_lost"].get<std::uint64_t>(), states / 16);
  const auto hb_rx = cr["heartbeats_received"].get<std::uint64_t>();
  EXPECT_LE(hb_rx, hb_sent);
  EXPECT_GE(hb_rx + 20, hb_sent) << "heartbeats lost beyond discovery";
  // Round trip measured on every state that echoes a new heartbeat; below one cycle because
  // the controller's hold time is subtracted.
  EXPECT_GE(wr["rtt_us"]["count"].get<std::uint64_t>(), states / 2);
  EXPECT_GT(wr["rtt_us"]["p50"].get<double>(), 0.0);
  EXPECT_LT(wr["rtt_us"]["p50"].get<double>(), 16000.0);
  EXPECT_EQ(cr["heap_allocations_after_init"].get<int>(), 0) << "the loop allocated with DDS on";
  EXPECT_EQ(cr["heartbeat_supervision"], "on");
  // The watchdog stopped 0.7 s before the controller: heartbeats lost, controlled stop.
  EXPECT_NE(cr["stop_reason"].get<std::string>().find("heartbeat"), std::string::npos)
      << cr.dump(2);
  ASSERT_FALSE(cr["heartbeat_loss_to_standstill_ms"].is_null());
  EXPECT_LE(cr["heartbeat_loss_to_standstill_ms"].get<double>(), kStandstillBoundMs);
  EXPECT_GE(cr["degradations"].get<int>(), 1);
  EXPECT_GT(cr["heartbeat_age_ms"]["p50"].get<double>(), 0.0);
}

TEST(TwoProcesses, InjectedDelayBelowLateGivesNoSlowDown) {
  Files f("delay_low");
  const fs::path tl = scratch("delay_low.timeline");
  std::ofstream(tl)
      << "# 30 ms more on the heartbeats from 1.5 s on: one 62 ms gap, below late (100 ms)\n"
         "1.5 delay_ms=30 dir=tx\n";
  Process c(bin("vigil-controller"), controller_args(221, 4.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(221)) << slurp(f.clog);
  Process w(bin("vigil-watchdog-impaired"),
            watchdog_args(221, 5.0, f.wreport, {"--link-timeline", tl.string()}), f.wlog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  w.kill_now();
  const auto cr = read_json(f.creport);
  EXPECT_EQ(cr["degradations"].get<int>(), 0) << cr.dump(2);
  EXPECT_LT(cr["heartbeat_age_ms"]["max"].get<double>(), kLateMs);
  const Trace tr = read_trace(f.ctrace);
  const Cols col(tr);
  ASSERT_TRUE(col.ok());
  // After the start-up ramp, the monitor speed never leaves 100 %.
  std::size_t full = 0;
  while (full < tr.rows.size() && tr.num(full, col.scale) < 0.9999) ++full;
  ASSERT_LT(full, tr.rows.size() / 2) << "never reached full speed";
  for (std::size_t i = full; i < tr.rows.size(); ++i) {
    ASSERT_EQ(tr.str(i, col.sup), "ok") << "row " << i;
    ASSERT_NEAR(tr.num(i, col.eff), 100.0, 1e-6) << "row " << i;
  }
}

TEST(TwoProcesses, InjectedDelayAboveLateSlowsDownAlongTheDocumentedCurve) {
  Files f("delay_high");
  const fs::path tl = scratch("delay_high.timeline");
  std::ofstream(tl)
      << "# 200 ms more on the heartbeats from 2 s on: one ~232 ms gap, between late and lost\n"
         "2.0 delay_ms=200 dir=tx\n";
  Process c(bin("vigil-controller"), controller_args(222, 4.5, f), f.clog);
  ASSERT_TRUE(wait_for_state(222)) << slurp(f.clog);
  Process w(bin("vigil-watchdog-impaired"),
            watchdog_args(222, 6.0, f.wreport, {"--link-timeline", tl.string()}), f.wlog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  w.kill_now();
  const auto cr = read_json(f.creport);
  EXPECT_EQ(cr["degradations"].get<int>(), 1) << "one entry into Late, none into Lost";
  const Trace tr = read_trace(f.ctrace);
  const Cols col(tr);
  ASSERT_TRUE(col.ok());
  const std::size_t first_ok = find_sup(tr, col, "ok");
  const std::size_t late = find_sup(tr, col, "late", first_ok);
  ASSERT_LT(late, tr.rows.size()) << "no slow-down at all";
  EXPECT_EQ(find_sup(tr, col, "lost", first_ok), tr.rows.size()) << "the gap stayed below lost";
  // Every cycle from the slow-down to the end follows the documented curve: the scale moves
  // towards the target of its age by at most the ramp.
  double min_scale = 1.0;
  for (std::size_t i = late - 1; i < tr.rows.size(); ++i) {
    const double prev = tr.num(i - 1, col.scale);
    const double target = curve_target(tr.num(i, col.age), tr.str(i, col.sup));
    const double expect = target < prev ? std::max(target, prev - kRampDownPerS * kCycleS)
                                        : std::min(target, prev + kRampUpPerS * kCycleS);
    EXPECT_NEAR(tr.num(i, col.scale), expect, 2e-3) << "row " << i << " age " << tr.num(i, col.age);
    EXPECT_NEAR(tr.num(i, col.eff), 100.0 * tr.num(i, col.scale), 0.05) << "row " << i;
    EXPECT_EQ(tr.str(i, col.stop), "none") << "row " << i;
    min_scale = std::min(min_scale, tr.num(i, col.scale));
  }
  EXPECT_LT(min_scale, 0.8) << "a real slow-down";
  EXPECT_GT(min_scale, 0.2) << "not a stop";
  EXPECT_GT(tr.num(tr.rows.size() - 1, col.scale), 0.999) << "back to full speed by the end";
  expect_ramped(tr, col, first_ok, tr.rows.size());
}

TEST(TwoProcesses, OutageStopsWithinTheDocumentedTimeThenRampsBackUp) {
  Files f("outage");
  Process c(bin("vigil-controller"), controller_args(223, 6.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(223)) << slurp(f.clog);
  Process w(bin("vigil-watchdog-impaired"),
            watchdog_args(223, 7.0, f.wreport, {"--link-outage", "2.5:1.0"}), f.wlog);
  ASSERT_EQ(c.wait(std::chrono::seconds(12)), 0) << slurp(f.clog);
  w.kill_now();
  const auto cr = read_json(f.creport);
  ASSERT_FALSE(cr["heartbeat_loss_to_standstill_ms"].is_null()) << cr.dump(2);
  EXPECT_LE(cr["heartbeat_loss_to_standstill_ms"].get<double>(), kStandstillBoundMs);
  EXPECT_GE(cr["degradations"].get<int>(), 2) << "late, then lost";
  const Trace tr = read_trace(f.ctrace);
  const Cols col(tr);
  ASSERT_TRUE(col.ok());
  const auto a = analyse_loss(tr, col);
  ASSERT_LT(a.lost, tr.rows.size()) << "the outage did not stop the robot";
  EXPECT_TRUE(a.moving_before_loss) << "the robot should be moving when the outage starts";
  EXPECT_TRUE(a.standstill_in_loss);
  ASSERT_LT(a.recovered, tr.rows.size()) << "heartbeats never came back";
  EXPECT_GT(a.moving_again, a.recovered) << "motion resumes after the outage";
  EXPECT_TRUE(a.full_speed_again) << "the scale ramps back up to 1";
  expect_ramped(tr, col, find_sup(tr, col, "ok"), tr.rows.size());
  // The outage is 1 s: the robot is held for about that long.
  const double held_s = tr.num(a.recovered, col.t) - tr.num(a.lost, col.t);
  EXPECT_GT(held_s, 0.5);
  EXPECT_LT(held_s, 1.2);
}

TEST(TwoProcesses, SigkillOfTheWatchdogStopsAndARestartedWatchdogResumesMotion) {
  Files f("sigkill");
  const fs::path w2report = scratch("sigkill_w2.json"), w2log = scratch("sigkill_w2.log");
  Process c(bin("vigil-controller"), controller_args(224, 8.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(224)) << slurp(f.clog);
  {
    Process w(bin("vigil-watchdog"), watchdog_args(224, 20.0, f.wreport), f.wlog);
    sleep_s(2.5);
    w.signal(SIGKILL);
    EXPECT_EQ(w.wait(std::chrono::seconds(2)), -1) << "killed, no exit code";
  }
  sleep_s(1.5);
  Process w2(bin("vigil-watchdog"), watchdog_args(224, 3.5, w2report), w2log);
  ASSERT_EQ(w2.wait(std::chrono::seconds(8)), 0) << slurp(w2log);
  ASSERT_EQ(c.wait(std::chrono::seconds(8)), 0) << slurp(f.clog);
  const auto cr = read_json(f.creport);
  ASSERT_FALSE(cr["heartbeat_loss_to_standstill_ms"].is_null()) << cr.dump(2);
  EXPECT_LE(cr["heartbeat_loss_to_standstill_ms"].get<double>(), kStandstillBoundMs);
  const Trace tr = read_trace(f.ctrace);
  const Cols col(tr);
  ASSERT_TRUE(col.ok());
  const auto a = analyse_loss(tr, col);
  ASSERT_LT(a.lost, tr.rows.size());
  EXPECT_TRUE(a.moving_before_loss);
  EXPECT_TRUE(a.standstill_in_loss);
  ASSERT_LT(a.recovered, tr.rows.size()) << "the restarted watchdog did not reconnect";
  EXPECT_GT(a.moving_again, a.recovered) << "motion resumes with the new watchdog";
  const auto w2r = read_json(f.wreport.parent_path() / "sigkill_w2.json");
  EXPECT_GT(w2r["states_received"].get<std::uint64_t>(), 50u);
  EXPECT_GT(w2r["rtt_us"]["count"].get<std::uint64_t>(), 20u)
      << "RTT measured with the new watchdog";
  EXPECT_EQ(cr["link"]["watchdog_restarts"].get<int>(), 1);
}

TEST(TwoProcesses, SigstopThenSigcontOfTheWatchdogStopsThenRecovers) {
  Files f("sigstop");
  Process c(bin("vigil-controller"), controller_args(225, 6.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(225)) << slurp(f.clog);
  Process w(bin("vigil-watchdog"), watchdog_args(225, 5.5, f.wreport), f.wlog);
  sleep_s(2.3);
  w.signal(SIGSTOP);
  sleep_s(1.0);
  w.signal(SIGCONT);
  ASSERT_EQ(w.wait(std::chrono::seconds(8)), 0) << slurp(f.wlog);
  ASSERT_EQ(c.wait(std::chrono::seconds(8)), 0) << slurp(f.clog);
  const auto cr = read_json(f.creport);
  ASSERT_FALSE(cr["heartbeat_loss_to_standstill_ms"].is_null()) << cr.dump(2);
  EXPECT_LE(cr["heartbeat_loss_to_standstill_ms"].get<double>(), kStandstillBoundMs);
  const Trace tr = read_trace(f.ctrace);
  const Cols col(tr);
  ASSERT_TRUE(col.ok());
  const auto a = analyse_loss(tr, col);
  ASSERT_LT(a.lost, tr.rows.size()) << "SIGSTOP did not stop the robot";
  EXPECT_TRUE(a.standstill_in_loss);
  ASSERT_LT(a.recovered, tr.rows.size()) << "no recovery after SIGCONT";
  EXPECT_GT(a.moving_again, a.recovered);
  EXPECT_TRUE(a.full_speed_again);
  const auto wr = read_json(f.wreport);
  // No burst of stale heartbeats after SIGCONT: the period restarts from the wake-up.
  EXPECT_LE(wr["heartbeats_sent"].get<std::uint64_t>(),
            static_cast<std::uint64_t>(4.5 / 0.032) + 4);
}

TEST(TwoProcesses, DuplicatedReorderedAndStaleMessagesAreIgnored) {
  Files f("dup");
  // Reordered samples are held 40 ms: longer than the 32 ms period, so the next one overtakes.
  const std::vector<std::string> imp = {
      "--link-duplicate", "0.3", "--link-reorder", "tx:0.2", "--link-reorder-extra-ms", "40"};
  auto cargs = imp;
  cargs.insert(cargs.end(), {"--link-seed", "11"});
  Process c(bin("vigil-controller"), controller_args(226, 4.0, f, cargs), f.clog);
  ASSERT_TRUE(wait_for_state(226)) << slurp(f.clog);
  auto wargs = imp;
  wargs.insert(wargs.end(), {"--link-seed", "12"});
  Process w(bin("vigil-watchdog-impaired"), watchdog_args(226, 5.0, f.wreport, wargs), f.wlog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  w.signal(SIGTERM);
  ASSERT_EQ(w.wait(std::chrono::seconds(5)), 0) << slurp(f.wlog);
  const auto cr = read_json(f.creport);
  const auto wr = read_json(f.wreport);
  // PC side: the copies and the overtaken samples never reach the monitor.
  EXPECT_GT(wr["states_duplicate"].get<int>(), 10);
  EXPECT_GT(wr["states_stale"].get<int>(), 5);
  EXPECT_EQ(wr["states_received"].get<int>() + wr["states_duplicate"].get<int>() +
                wr["states_stale"].get<int>(),
            wr["link"]["rx"]["delivered"].get<int>());
  EXPECT_EQ(wr["monitor_calls"].get<int>(), wr["states_received"].get<int>());
  // Controller side: dropped before the firmware, which gets each heartbeat once, in order.
  EXPECT_GT(cr["link"]["duplicates_dropped"].get<int>(), 10);
  EXPECT_GT(cr["link"]["stale_dropped"].get<int>(), 5);
  EXPECT_EQ(cr["heartbeats_received"].get<int>(), cr["link"]["heartbeats_taken"].get<int>());
  const auto& l = cr["link"];
  // Two heartbeats in one cycle (a late cycle on a loaded machine): only the newest is taken,
  // the older one is superseded; a full staging queue drops (flood_dropped).
  int flood = 0;
  for (const auto& [kind, n] : l["flood_dropped"].items()) flood += n.get<int>();
  EXPECT_EQ(l["rx"]["delivered"].get<int>(),
            l["heartbeats_taken"].get<int>() + l["requests_taken"].get<int>() +
                l["motions_taken"].get<int>() + l["duplicates_dropped"].get<int>() +
                l["stale_dropped"].get<int>() + l["malformed"].get<int>() +
                l["heartbeats_superseded"].get<int>() + flood)
      << "every message the link delivered is either taken once or dropped: " << l.dump();
}
