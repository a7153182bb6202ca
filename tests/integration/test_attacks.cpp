// A third participant (vigil-attacker) against vigil-controller and vigil-watchdog: forged
// heartbeats after the watchdog is killed, a forged motion, forged speed requests, forged
// states, out-of-range motions and heartbeats (docs/link.md, "Attacks the tests make").
// Each attack runs in three set-ups (docs/security.md):
//   insecure   everything --insecure: the link's own defences (one bound watchdog, per-kind
//              queues, validation) are all there is;
//   no_creds   controller and watchdog secure (the default), the attacker without credentials;
//   viewer     both secure, the attacker with a valid identity whose permissions allow no
//              writing (the read-only viewer role).
// The validation attacks need the attacker bound as the watchdog, so they run insecure and
// with a (stolen) watchdog identity: credentials do not make an out-of-range sample valid.
// Each test: its own DDS domain (insecure 110..115, no_creds 150..155, viewer 160..165,
// watchdog identity 166..167), bounded durations, children always killed.
#include <gtest/gtest.h>

#include "process.hpp"

using namespace vigil::test;

namespace {

enum class LinkSetup { Insecure, NoCredentials, Viewer, WatchdogIdentity };

const char* name(LinkSetup s) {
  switch (s) {
    case LinkSetup::Insecure:
      return "insecure";
    case LinkSetup::NoCredentials:
      return "no_creds";
    case LinkSetup::Viewer:
      return "viewer";
    case LinkSetup::WatchdogIdentity:
      return "watchdog_identity";
  }
  return "?";
}
bool secure(LinkSetup s) { return s != LinkSetup::Insecure; }
/// The domain of attack k (0..5) in this set-up.
int domain(LinkSetup s, int k) {
  switch (s) {
    case LinkSetup::Insecure:
      return 110 + k;
    case LinkSetup::NoCredentials:
      return 150 + k;
    case LinkSetup::Viewer:
      return 160 + k;
    case LinkSetup::WatchdogIdentity:
      return 166 + (k - 4);  // only the validation attacks (k = 4, 5)
  }
  return 0;
}

/// The controller/watchdog files and the attacker's report and log.
struct Files : RunFiles {
  fs::path areport, alog;
  explicit Files(const std::string& tag)
      : RunFiles(tag), areport(scratch(tag + "_a.json")), alog(scratch(tag + "_a.log")) {}
};

std::vector<std::string> setup_args(LinkSetup s) {
  if (!secure(s)) return {"--insecure"};
  return {};
}
std::vector<std::string> controller_args(LinkSetup s, int domain, double duration_s,
                                         const Files& f) {
  return vigil::test::controller_args(domain, duration_s, f, setup_args(s));
}
std::vector<std::string> watchdog_args(LinkSetup s, int domain, double duration_s, const Files& f) {
  return vigil::test::watchdog_args(domain, duration_s, f.wreport, setup_args(s));
}
std::vector<std::string> attacker_args(LinkSetup s, int domain, const std::string& mode,
                                       double duration_s, const Files& f,
                                       std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"--domain", std::to_string(domain), "--mode",
                                mode,       "--duration",           std::to_string(duration_s),
                                "--report", f.areport.string()};
  if (s == LinkSetup::Viewer) a.insert(a.end(), {"--identity", "viewer"});
  if (s == LinkSetup::WatchdogIdentity) a.insert(a.end(), {"--identity", "watchdog"});
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
/// The counter at a JSON pointer ("/link/nacks"), 0 when absent (an older report fails cleanly).
std::uint64_t u(const nlohmann::json& j, const std::string& ptr) {
  const nlohmann::json::json_pointer p(ptr);
  return j.contains(p) && j.at(p).is_number() ? j.at(p).get<std::uint64_t>() : 0;
}
/// True when the attacker's report lists a refused writer on `topic`.
bool writer_refused(const nlohmann::json& ar, const std::string& topic) {
  if (!ar.contains("writers_refused")) return false;
  for (const auto& w : ar["writers_refused"]) {
    if (w.is_string() && w.get<std::string>().rfind(topic + ":", 0) == 0) return true;
  }
  return false;
}

class Attacks : public ::testing::TestWithParam<LinkSetup> {};
class Validation : public ::testing::TestWithParam<LinkSetup> {};

}  // namespace

TEST_P(Attacks, KilledWatchdogEndsInAHeartbeatStopWhileAnAttackerForgesHeartbeats) {
  const LinkSetup setup = GetParam();
  const int d = domain(setup, 0);
  Files f(std::string("att_kill_") + name(setup));
  Process c(bin("vigil-controller"), controller_args(setup, d, 9.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(d, 30.0, secure(setup))) << slurp(f.clog);
  Process w(bin("vigil-watchdog"), watchdog_args(setup, d, 30.0, f), f.wlog);
  sleep_s(1.5);
  Process a(bin("vigil-attacker"), attacker_args(setup, d, "forge-heartbeats", 6.5, f), f.alog);
  sleep_s(2.0);
  w.signal(SIGKILL);
  EXPECT_EQ(w.wait(std::chrono::seconds(2)), -1);
  ASSERT_EQ(a.wait(std::chrono::seconds(10)), 0) << slurp(f.alog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  const auto cr = read_json(f.creport);
  const auto ar = read_json(f.areport);
  EXPECT_EQ(u(cr, "/link/binding/bindings"), 1u) << "only the genuine watchdog was ever bound";
  EXPECT_EQ(u(cr, "/link/binding/lost"), 1u);
  if (setup == LinkSetup::Insecure) {
    EXPECT_GT(u(cr, "/link/binding/refused/heartbeat"), 50u) << cr.dump(2);
    EXPECT_GE(u(cr, "/link/binding/intruders"), 1u)
        << "the attacker was heard while the watchdog was live";
  } else {
    // Secure: the attacker's heartbeats never reach the controller's link at all.
    EXPECT_EQ(u(cr, "/link/binding/refused/heartbeat"), 0u) << cr.dump(2);
    EXPECT_EQ(u(cr, "/link/binding/intruders"), 0u) << cr.dump(2);
  }
  if (setup == LinkSetup::Viewer) {
    EXPECT_TRUE(writer_refused(ar, "vigil_heartbeat")) << ar.dump(2);
  }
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

TEST_P(Attacks, ForgedMotionIsNeitherAcknowledgedNorExecuted) {
  const LinkSetup setup = GetParam();
  const int d = domain(setup, 1);
  Files f(std::string("att_motion_") + name(setup));
  Process c(bin("vigil-controller"), controller_args(setup, d, 5.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(d, 30.0, secure(setup))) << slurp(f.clog);
  Process w(bin("vigil-watchdog"), watchdog_args(setup, d, 30.0, f), f.wlog);
  sleep_s(1.0);
  Process a(bin("vigil-attacker"), attacker_args(setup, d, "forge-motion", 2.5, f), f.alog);
  ASSERT_EQ(a.wait(std::chrono::seconds(8)), 0) << slurp(f.alog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  const auto cr = read_json(f.creport);
  const auto ar = read_json(f.areport);
  if (setup == LinkSetup::Viewer) {
    EXPECT_TRUE(writer_refused(ar, "vigil_motion")) << ar.dump(2);
  } else {
    ASSERT_EQ(u(ar, "/sent/motion_forged"), 1u) << ar.dump(2);
  }
  EXPECT_EQ(u(cr, "/link/motions_taken"), 0u)
      << "the watchdog sends no motions: any taken is forged";
  if (setup == LinkSetup::Insecure) {
    EXPECT_GE(u(cr, "/link/binding/refused/motion"), 1u) << cr.dump(2);
  }
  EXPECT_EQ(u(ar, "/acks_seen/motion:accepted"), 0u) << ar.dump(2);
}

TEST_P(Attacks, ForgedSpeedRequestsDoNotOverrideTheWatchdog) {
  const LinkSetup setup = GetParam();
  const int d = domain(setup, 2);
  Files f(std::string("att_speed_") + name(setup));
  Process c(bin("vigil-controller"), controller_args(setup, d, 5.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(d, 30.0, secure(setup))) << slurp(f.clog);
  Process w(bin("vigil-watchdog"), watchdog_args(setup, d, 30.0, f), f.wlog);
  sleep_s(1.0);
  Process a(bin("vigil-attacker"), attacker_args(setup, d, "forge-speed", 3.0, f, {"--pct", "37"}),
            f.alog);
  ASSERT_EQ(a.wait(std::chrono::seconds(8)), 0) << slurp(f.alog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  const auto cr = read_json(f.creport);
  const auto ar = read_json(f.areport);
  if (setup == LinkSetup::Viewer) {
    EXPECT_TRUE(writer_refused(ar, "vigil_request")) << ar.dump(2);
  } else {
    EXPECT_GT(u(ar, "/sent/monitor_speed"), 100u) << ar.dump(2);
  }
  if (setup == LinkSetup::Insecure) {
    EXPECT_GT(u(cr, "/link/binding/refused/monitor_speed"), 100u) << cr.dump(2);
  } else {
    EXPECT_EQ(u(cr, "/link/binding/refused/monitor_speed"), 0u)
        << "nothing of the attacker arrives";
  }
  const Trace tr = read_trace(f.ctrace);
  const int cmd = tr.col("monitor_cmd_pct");
  ASSERT_GE(cmd, 0);
  ASSERT_GT(tr.rows.size(), 100u);
  for (std::size_t i = 0; i < tr.rows.size(); ++i) {
    ASSERT_NE(tr.num(i, cmd), 37.0) << "a forged speed request was applied (row " << i << ")";
  }
}

TEST_P(Attacks, ForgedStatesDoNotReachTheWatchdogsDecision) {
  const LinkSetup setup = GetParam();
  const int d = domain(setup, 3);
  Files f(std::string("att_state_") + name(setup));
  Process c(bin("vigil-controller"), controller_args(setup, d, 5.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(d, 30.0, secure(setup))) << slurp(f.clog);
  Process w(bin("vigil-watchdog"), watchdog_args(setup, d, 4.0, f), f.wlog);
  sleep_s(1.0);
  Process a(bin("vigil-attacker"),
            attacker_args(setup, d, "forge-state", 2.5, f, {"--rate-hz", "500"}), f.alog);
  ASSERT_EQ(a.wait(std::chrono::seconds(8)), 0) << slurp(f.alog);
  ASSERT_EQ(w.wait(std::chrono::seconds(10)), 0) << slurp(f.wlog);
  const auto wr = read_json(f.wreport);
  const auto ar = read_json(f.areport);
  if (setup == LinkSetup::Viewer) {
    EXPECT_TRUE(writer_refused(ar, "vigil_state")) << ar.dump(2);
  } else {
    EXPECT_GT(u(ar, "/sent/state"), 500u) << ar.dump(2);
  }
  if (setup == LinkSetup::Insecure) {
    EXPECT_GT(u(wr, "/link/foreign_states"), 500u) << wr.dump(2);
    EXPECT_GE(u(wr, "/link/controller_intruders"), 1u);
  } else {
    EXPECT_EQ(u(wr, "/link/foreign_states"), 0u) << "no forged state arrives at a secure watchdog";
  }
  EXPECT_EQ(u(wr, "/controller_restarts"), 0u)
      << "forged states must not look like a controller restart";
  EXPECT_EQ(u(wr, "/estop_requests"), 0u) << "no false e-stop from forged states";
  EXPECT_LT(wr.value(nlohmann::json::json_pointer("/rtt_us/p99"), 1e9), 1e6)
      << "forged echoes never enter the RTT";
  EXPECT_GT(u(wr, "/states_received"), 60u) << "the genuine states still arrive";
}

TEST_P(Validation, OutOfRangeMotionsAreNackedWithTheirReason) {
  const LinkSetup setup = GetParam();
  const int d = domain(setup, 4);
  Files f(std::string("att_badmotion_") + name(setup));
  // No watchdog: the attacker is the only (bound) writer, so its samples reach validation.
  Process c(bin("vigil-controller"), controller_args(setup, d, 5.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(d, 30.0, secure(setup))) << slurp(f.clog);
  Process a(bin("vigil-attacker"), attacker_args(setup, d, "bad-motion", 3.0, f), f.alog);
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

TEST_P(Validation, OutOfRangeHeartbeatsAreRejectedAndCounted) {
  const LinkSetup setup = GetParam();
  const int d = domain(setup, 5);
  Files f(std::string("att_badhb_") + name(setup));
  Process c(bin("vigil-controller"), controller_args(setup, d, 4.0, f), f.clog);
  ASSERT_TRUE(wait_for_state(d, 30.0, secure(setup))) << slurp(f.clog);
  Process a(bin("vigil-attacker"), attacker_args(setup, d, "bad-heartbeat", 2.5, f), f.alog);
  ASSERT_EQ(a.wait(std::chrono::seconds(8)), 0) << slurp(f.alog);
  ASSERT_EQ(c.wait(std::chrono::seconds(10)), 0) << slurp(f.clog);
  const auto cr = read_json(f.creport);
  const nlohmann::json l = cr.contains("link") ? cr["link"] : nlohmann::json::object();
  EXPECT_GE(u(l, "/rejected/sequence_jump"), 3u) << l.dump(2);
  EXPECT_GE(u(l, "/rejected/time_implausible"), 3u) << l.dump(2);
  EXPECT_LT(u(l, "/gaps"), 100u) << "an extreme sequence number must not drive the gap counter";
  EXPECT_GT(u(l, "/heartbeats_taken"), 30u) << "the valid heartbeats in between are taken";
}

INSTANTIATE_TEST_SUITE_P(Setups, Attacks,
                         ::testing::Values(LinkSetup::Insecure, LinkSetup::NoCredentials,
                                           LinkSetup::Viewer),
                         [](const ::testing::TestParamInfo<LinkSetup>& i) {
                           return std::string(name(i.param));
                         });
INSTANTIATE_TEST_SUITE_P(Setups, Validation,
                         ::testing::Values(LinkSetup::Insecure, LinkSetup::WatchdogIdentity),
                         [](const ::testing::TestParamInfo<LinkSetup>& i) {
                           return std::string(name(i.param));
                         });
