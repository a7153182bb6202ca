// A third participant (vigil-attacker) against vigil-controller and vigil-watchdog, insecure
// mode: forged heartbeats after the watchdog is killed, a forged motion, forged speed requests,
// forged states, out-of-range motions and heartbeats (docs/link.md, "Attacks the tests make").
// Each test: its own DDS domain (110..119), bounded durations, children always killed.
#include <gtest/gtest.h>

#include "process.hpp"

using namespace vigil::test;

namespace {

struct Files {
  fs::path creport, ctrace, clog, wreport, wlog, areport, alog;
  explicit Files(const std::string& tag)
      : creport(scratch(tag + "_c.json")),
        ctrace(scratch(tag + "_c.csv")),
        clog(scratch(tag + "_c.log")),
        wreport(scratch(tag + "_w.json")),
        wlog(scratch(tag + "_w.log")),
        areport(scratch(tag + "_a.json")),
        alog(scratch(tag + "_a.log")) {}
};

std::vector<std::string> controller_args(int domain, double duration_s, const Files& f) {
  return {"--domain", std::to_string(domain), "--duration", std::to_string(duration_s), "--rt-priority", "0",
          "--report", f.creport.string(), "--trace", f.ctrace.string()};
}
std::vector<std::string> watchdog_args(int domain, double duration_s, const Files& f) {
  return {"--domain", std::to_string(domain), "--duration", std::to_string(duration_s), "--rt-priority", "0",
          "--quiet", "--report", f.wreport.string()};
}
std::vector<std::string> attacker_args(int domain, const std::string& mode, double duration_s, const Files& f,
                                       std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"--domain", std::to_string(domain), "--mode", mode, "--duration",
                                std::to_string(duration_s), "--report", f.areport.string()};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
/// The counter at a JSON pointer ("/link/nacks"), 0 when absent (an older report fails cleanly).
std::uint64_t u(const nlohmann::json& j, const std::string& ptr) {
  const nlohmann::json::json_pointer p(ptr);
  return j.contains(p) && j.at(p).is_number() ? j.at(p).get<std::uint64_t>() : 0;
}

}  // namespace

TEST(Attacks, KilledWatchdogEndsInAHeartbeatStopWhileAnAttackerForgesHeartbeats) {
  Files f("att_kill");
  Process c(bin("vigil-controller"), controller_args(110, 9.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(110)) << slurp(f.clog);
  Process w(bin("vigil-watchdog"), watchdog_args(110, 30.0, f), f.wlog);
  sleep_s(1.5);
  Process a(bin("vigil-attacker"), attacker_args(110, "forge-heartbeats", 6.5, f), f.alog);
  sleep_s(2.0);
  w.signal(SIGKILL);
  EXPECT_EQ(w.wait(std::chrono::seconds(2)), -1);
  ASSERT_EQ(a.wait(std::chrono::seconds(10)), 0) << slurp(f.alog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  const auto cr = read_json(f.creport);
  EXPECT_GT(u(cr, "/link/binding/refused/heartbeat"), 50u) << cr.dump(2);
  EXPECT_GE(u(cr, "/link/binding/intruders"), 1u) << "the attacker was heard while the watchdog was live";
  EXPECT_EQ(u(cr, "/link/binding/bindings"), 1u) << "only the genuine watchdog was ever bound";
  EXPECT_EQ(u(cr, "/link/binding/lost"), 1u);
  // After the kill: lost, and never ok again, although forged heartbeats kept coming.
  const Trace tr = read_trace(f.ctrace);
  const int sup = tr.col("supervision"), moving = tr.col("moving"), t = tr.col("time_s");
  ASSERT_GE(sup, 0);
  std::size_t lost = tr.rows.size();
  for (std::size_t i = 0; i < tr.rows.size(); ++i) {
    if (tr.str(i, sup) == "lost") {
      lost = i;
      break;
    }
  }
  ASSERT_LT(lost, tr.rows.size()) << "the heartbeat stop never came";
  for (std::size_t i = lost; i < tr.rows.size(); ++i) {
    ASSERT_EQ(tr.str(i, sup), "lost") << "supervision left 'lost' at t = " << tr.num(i, t) << " s";
  }
  EXPECT_EQ(tr.str(tr.rows.size() - 1, moving), "0") << "the robot ends at standstill";
}

TEST(Attacks, ForgedMotionIsNeitherAcknowledgedNorExecuted) {
  Files f("att_motion");
  Process c(bin("vigil-controller"), controller_args(111, 5.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(111)) << slurp(f.clog);
  Process w(bin("vigil-watchdog"), watchdog_args(111, 30.0, f), f.wlog);
  sleep_s(1.0);
  Process a(bin("vigil-attacker"), attacker_args(111, "forge-motion", 2.5, f), f.alog);
  ASSERT_EQ(a.wait(std::chrono::seconds(8)), 0) << slurp(f.alog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  const auto cr = read_json(f.creport);
  const auto ar = read_json(f.areport);
  ASSERT_EQ(u(ar, "/sent/motion_forged"), 1u) << ar.dump(2);
  EXPECT_EQ(u(cr, "/link/motions_taken"), 0u) << "the watchdog sends no motions: any taken is forged";
  EXPECT_GE(u(cr, "/link/binding/refused/motion"), 1u) << cr.dump(2);
  EXPECT_EQ(u(ar, "/acks_seen/motion:accepted"), 0u) << ar.dump(2);
}

TEST(Attacks, ForgedSpeedRequestsDoNotOverrideTheWatchdog) {
  Files f("att_speed");
  Process c(bin("vigil-controller"), controller_args(112, 5.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(112)) << slurp(f.clog);
  Process w(bin("vigil-watchdog"), watchdog_args(112, 30.0, f), f.wlog);
  sleep_s(1.0);
  Process a(bin("vigil-attacker"), attacker_args(112, "forge-speed", 3.0, f, {"--pct", "37"}), f.alog);
  ASSERT_EQ(a.wait(std::chrono::seconds(8)), 0) << slurp(f.alog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  const auto cr = read_json(f.creport);
  const auto ar = read_json(f.areport);
  EXPECT_GT(u(ar, "/sent/monitor_speed"), 100u) << ar.dump(2);
  EXPECT_GT(u(cr, "/link/binding/refused/monitor_speed"), 100u) << cr.dump(2);
  const Trace tr = read_trace(f.ctrace);
  const int cmd = tr.col("monitor_cmd_pct");
  ASSERT_GE(cmd, 0);
  for (std::size_t i = 0; i < tr.rows.size(); ++i) {
    ASSERT_NE(tr.num(i, cmd), 37.0) << "a forged speed request was applied (row " << i << ")";
  }
}

TEST(Attacks, ForgedStatesDoNotReachTheWatchdogsDecision) {
  Files f("att_state");
  Process c(bin("vigil-controller"), controller_args(113, 5.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(113)) << slurp(f.clog);
  Process w(bin("vigil-watchdog"), watchdog_args(113, 4.0, f), f.wlog);
  sleep_s(1.0);
  Process a(bin("vigil-attacker"), attacker_args(113, "forge-state", 2.5, f, {"--rate-hz", "500"}), f.alog);
  ASSERT_EQ(a.wait(std::chrono::seconds(8)), 0) << slurp(f.alog);
  ASSERT_EQ(w.wait(std::chrono::seconds(10)), 0) << slurp(f.wlog);
  const auto wr = read_json(f.wreport);
  const auto ar = read_json(f.areport);
  EXPECT_GT(u(ar, "/sent/state"), 500u) << ar.dump(2);
  EXPECT_GT(u(wr, "/link/foreign_states"), 500u) << wr.dump(2);
  EXPECT_GE(u(wr, "/link/controller_intruders"), 1u);
  EXPECT_EQ(u(wr, "/controller_restarts"), 0u) << "forged states must not look like a controller restart";
  EXPECT_EQ(u(wr, "/estop_requests"), 0u) << "no false e-stop from forged states";
  EXPECT_LT(wr.value(nlohmann::json::json_pointer("/rtt_us/p99"), 1e9), 1e6) << "forged echoes never enter the RTT";
  EXPECT_GT(u(wr, "/states_received"), 60u) << "the genuine states still arrive";
}

TEST(Attacks, OutOfRangeMotionsAreNackedWithTheirReason) {
  Files f("att_badmotion");
  // No watchdog: the attacker is the only (bound) writer, so its samples reach validation.
  Process c(bin("vigil-controller"), controller_args(114, 5.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(114)) << slurp(f.clog);
  Process a(bin("vigil-attacker"), attacker_args(114, "bad-motion", 3.0, f), f.alog);
  ASSERT_EQ(a.wait(std::chrono::seconds(8)), 0) << slurp(f.alog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  const auto cr = read_json(f.creport);
  const auto ar = read_json(f.areport);
  const nlohmann::json acks = ar.contains("acks_seen") ? ar["acks_seen"] : nlohmann::json::object();
  EXPECT_EQ(u(acks, "/motion:rejected_joint_limit"), 1u) << ar.dump(2);
  EXPECT_EQ(u(acks, "/motion:rejected_malformed"), 1u) << ar.dump(2);
  EXPECT_TRUE(acks.find("motion:accepted") == acks.end()) << ar.dump(2);
  EXPECT_GE(u(cr, "/link/rejected/out_of_range"), 1u) << cr.dump(2);
  EXPECT_GE(u(cr, "/link/nacks"), 1u);
  EXPECT_NE(cr.value("stop_reason", std::string()), "program_error")
      << "a rejected motion never reaches the queue";
}

TEST(Attacks, OutOfRangeHeartbeatsAreRejectedAndCounted) {
  Files f("att_badhb");
  Process c(bin("vigil-controller"), controller_args(115, 4.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(115)) << slurp(f.clog);
  Process a(bin("vigil-attacker"), attacker_args(115, "bad-heartbeat", 2.5, f), f.alog);
  ASSERT_EQ(a.wait(std::chrono::seconds(8)), 0) << slurp(f.alog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  const auto cr = read_json(f.creport);
  const nlohmann::json l = cr.contains("link") ? cr["link"] : nlohmann::json::object();
  EXPECT_GE(u(l, "/rejected/sequence_jump"), 3u) << l.dump(2);
  EXPECT_GE(u(l, "/rejected/time_implausible"), 3u) << l.dump(2);
  EXPECT_LT(u(l, "/gaps"), 100u) << "an extreme sequence number must not drive the gap counter";
  EXPECT_GT(u(l, "/heartbeats_taken"), 30u) << "the valid heartbeats in between are taken";
}
