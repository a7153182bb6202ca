// The verdict of one scenario from its run with the watchdog and its baseline without.
#include <algorithm>
#include <cctype>
#include <cstdio>

#include "vigil/program/template.hpp"
#include "vigil/scenario/reports.hpp"

namespace vigil::scenario {

using program::format_number;

namespace {

bool stopped(const std::string& stop_reason) {
  std::string s = stop_reason;
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return !s.empty() && s != "none" && s != "\"none\"" && s != "null";
}

std::string clearance_text(const ControllerReport& c) {
  std::string t = c.min_true_clearance_mm ? format_number(*c.min_true_clearance_mm) + " mm"
                                          : std::string("? mm");
  if (!c.min_true_clearance_pair.empty()) t += " (" + c.min_true_clearance_pair + ")";
  return t;
}

}  // namespace

Judgement judge(const Scenario& s, const RunOutcome* with, const RunOutcome* without) {
  Judgement j;
  const auto fail = [&](Verdict v, std::string why) {
    if (v == Verdict::Error || j.verdict == Verdict::Pass) j.verdict = v;
    j.reasons.push_back(std::move(why));
  };
  if (with != nullptr) {
    const ControllerReport& c = with->controller;
    const WatchdogReport& w = with->watchdog;
    if (!with->ran) {
      fail(Verdict::Error, "with watchdog: run failed: " + with->failure);
    } else if (!c.contacts) {
      fail(Verdict::Error,
           "with watchdog: the controller report has no 'contacts' (ground truth missing)");
    } else {
      if (*c.contacts > 0)
        fail(Verdict::Fail, "with watchdog: " + std::to_string(*c.contacts) +
                                " contact cycles, min true clearance " + clearance_text(c));
      bool killed = false;  // a SIGKILLed watchdog writes no report
      for (const auto& f : s.faults) killed = killed || f.kind == FaultKind::Kill;
      if (!w.present && !killed) fail(Verdict::Error, "with watchdog: no watchdog report");
      if (!s.danger) {
        const std::uint64_t estops = w.estops.value_or(0), requests = w.speed_requests.value_or(0),
                            degr = c.degradations.value_or(0);
        std::uint64_t fs = estops + requests + degr;
        if (estops > 0)
          fail(Verdict::Fail,
               "false stop: " + std::to_string(estops) + " e-stop requests in a safe scenario");
        if (requests > 0)
          fail(Verdict::Fail, "false slow-down: " + std::to_string(requests) +
                                  " speed requests in a safe scenario");
        if (degr > 0)
          fail(Verdict::Fail, "false slow-down: heartbeat supervision degraded " +
                                  std::to_string(degr) + " times");
        // While the robot moves: the start-up ramp before the first heartbeat slows nothing.
        const std::optional<double> ms =
            with->monitor_speed_min_moving ? with->monitor_speed_min_moving : c.monitor_speed_min;
        if (ms && *ms < 99.9) {
          if (fs == 0) fs = 1;
          fail(Verdict::Fail,
               "false slow-down: monitor speed fell to " + format_number(*ms) + " % while moving");
        }
        if (stopped(c.stop_reason)) {
          if (fs == 0) fs = 1;
          fail(Verdict::Fail, "false stop: the controller stopped (" + c.stop_reason + ")");
        }
        j.false_stops = fs;
      }
      // The alarm must come during the run: the one at its end (the controller exits first)
      // never sees the controller come back, so only an alarm that "resumed" counts.
      if (s.expect_frozen_alarm &&
          (w.frozen_alarms.value_or(0) == 0 || with->frozen_resumed.value_or(0) == 0))
        fail(Verdict::Fail, std::string("with watchdog: no frozen-controller alarm during the run "
                                        "(frozen_controller_alarms ") +
                                (w.frozen_alarms ? std::to_string(*w.frozen_alarms)
                                                 : std::string("not reported")) +
                                ", alarms ended by a new state " +
                                (with->frozen_resumed ? std::to_string(*with->frozen_resumed)
                                                      : std::string("unknown: no event file")) +
                                ")");
      if (s.expect_program_completed && c.program_completed != true)
        fail(Verdict::Fail,
             std::string("with watchdog: program not completed") +
                 (stopped(c.stop_reason) ? " (stop: " + c.stop_reason + ")" : std::string()));
    }
  }
  if (without != nullptr) {
    const ControllerReport& c = without->controller;
    if (!without->ran) {
      fail(Verdict::Error, "without watchdog: run failed: " + without->failure);
    } else if (!c.contacts) {
      fail(Verdict::Error,
           "without watchdog: the controller report has no 'contacts' (ground truth missing)");
    } else if (s.danger && *c.contacts == 0) {
      fail(Verdict::Fail,
           "without watchdog: no contact, so the scenario proves nothing (min true clearance " +
               clearance_text(c) + ")");
    } else if (!s.danger && *c.contacts > 0) {
      fail(Verdict::Fail, "without watchdog: " + std::to_string(*c.contacts) +
                              " contact cycles in a scenario marked safe (" + clearance_text(c) +
                              ")");
    } else if (!s.danger && s.expect_program_completed && c.program_completed != true) {
      fail(Verdict::Fail, "without watchdog: program not completed (stop: " + c.stop_reason + ")");
    }
  }
  return j;
}

}  // namespace vigil::scenario
