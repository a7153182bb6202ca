// Battery summary: JSON (docs/reports/scenario-summary.md) and a markdown table.
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "vigil/program/template.hpp"
#include "vigil/scenario/runner.hpp"

namespace vigil::scenario {

using program::format_number;

namespace {

using json = nlohmann::json;

template <typename T>
json opt(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

json round1(const std::optional<double>& v) {
  return v ? json(std::round(*v * 10.0) / 10.0) : json(nullptr);
}

std::string cell(const std::optional<std::uint64_t>& v) { return v ? std::to_string(*v) : "–"; }
std::string cell(const std::optional<double>& v) {
  if (!v) return "–";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", *v);
  return b;
}

json run_json(const RunOutcome& r) {
  json j;
  j["ran"] = r.ran;
  if (!r.failure.empty()) j["failure"] = r.failure;
  j["dir"] = r.dir.string();
  j["wall_s"] = std::round(r.wall_s * 100.0) / 100.0;
  j["contacts"] = opt(r.controller.contacts);
  j["min_true_clearance_mm"] = round1(r.controller.min_true_clearance_mm);
  j["min_true_clearance_pair"] = r.controller.min_true_clearance_pair;
  j["program_completed"] = opt(r.controller.program_completed);
  j["stop_reason"] = r.controller.stop_reason;
  j["monitor_speed_min"] = opt(r.controller.monitor_speed_min);
  j["monitor_speed_min_moving"] = opt(r.monitor_speed_min_moving);
  j["controller_cycles"] = r.controller.cycles;
  j["duration_s"] =
      std::round(static_cast<double>(r.controller.cycles) * r.controller.period_ms / 10.0) / 100.0;
  if (r.with_watchdog) {
    j["load_processes"] = r.load_processes;
    j["degradations"] = opt(r.controller.degradations);
    j["estops"] = opt(r.watchdog.estops);
    j["speed_requests"] = opt(r.watchdog.speed_requests);
    j["warnings"] = opt(r.watchdog.warnings);
    j["min_predicted_clearance_mm"] = round1(r.watchdog.min_predicted_clearance_mm);
    j["query_us_p99"] = opt(r.watchdog.query_us_p99);
    j["query_us_max"] = opt(r.watchdog.query_us_max);
    j["rtt_us_p99"] = opt(r.watchdog.rtt_us_p99);
    j["stops_by_cause"] = r.watchdog.stops_by_cause;
    j["slowdowns_by_cause"] = r.watchdog.slowdowns_by_cause;
    j["frozen_controller_alarms"] = opt(r.watchdog.frozen_alarms);
    j["frozen_alarms_resumed"] = opt(r.frozen_resumed);
    j["samples_over_period"] = opt(r.watchdog.samples_over_period);
    j["sample_ms_max"] = opt(r.watchdog.sample_ms_max);
    j["budget_exhausted_samples"] = opt(r.watchdog.budget_exhausted_samples);
    if (!r.watchdog.first_decision.empty()) j["first_decision"] = r.watchdog.first_decision;
  }
  if (!r.plot.empty()) j["plot"] = r.plot.string();
  if (r.closest_relative) {
    const ClosestPair& c = *r.closest_relative;
    j["closest_pair_relative"] = {
        {"pair", c.name},
        {"min_clearance_mm", std::round(c.min_clearance_mm * 10.0) / 10.0},
        {"d_low_mm", c.d_low_mm},
        {"d_high_mm", c.d_high_mm},
        {"margin_to_d_low_mm", std::round(c.margin_to_d_low_mm() * 10.0) / 10.0}};
  } else {
    j["closest_pair_relative"] = nullptr;
  }
  return j;
}

/// The table's "closest to d_low" cell: the pair nearest its thresholds, its smallest
/// clearance, its d_low and the margin between them ("–" without a trace).
std::string closest_cell(const RunOutcome& r) {
  if (!r.closest_relative) return "–";
  const ClosestPair& c = *r.closest_relative;
  char b[256];
  std::snprintf(b, sizeof b, "%s: %.1f mm, d_low %.1f (%+.1f)", c.name.c_str(), c.min_clearance_mm,
                c.d_low_mm, c.margin_to_d_low_mm());
  return b;
}

/// The causes in report order, with the summary's wording.
constexpr std::array<std::pair<const char*, const char*>, 5> kCauses{{
    {"predicted_violation", "predicted violation of a pair's d_low"},
    {"unproven_within_budget", "unproven within the query budget"},
    {"query_failed", "geometry query failed"},
    {"link_fault", "link fault (controller's heartbeat supervision)"},
    {"frozen_controller", "frozen controller"},
}};

/// One scenario's row of the battery summary.
json scenario_row(const ScenarioResult& r) {
  const Scenario& s = r.scenario;
  json row;
  row["name"] = s.name;
  row["base"] = s.base_name;
  row["file"] = s.file.string();
  row["input"] = s.input == InputKind::Pendant   ? "pendant"
                 : s.input == InputKind::Program ? "program"
                                                 : "default";
  row["danger"] = s.danger;
  row["speed"] = s.speed_label;
  row["speed_pct"] = s.speed_pct;
  row["link"] = s.link_label;
  row["link_delay_ms"] = s.link.delay_ms;
  row["link_jitter_ms"] = s.link.jitter_ms;
  row["link_loss"] = s.link.loss;
  row["link_burst"] = s.link.burst;
  row["link_direction"] = to_string(s.link.direction);
  json faults = json::array();
  for (const auto& f : s.faults)
    faults.push_back(
        {{"kind", to_string(f.kind)}, {"at_s", f.at_s}, {"target", to_string(f.target)}});
  row["faults"] = faults;
  row["load"] = s.load;
  row["duration_s"] = s.duration_s;
  row["contacts_with_watchdog"] = r.has_with ? opt(r.with.controller.contacts) : json(nullptr);
  row["contacts_without_watchdog"] =
      r.has_without ? opt(r.without.controller.contacts) : json(nullptr);
  row["min_true_clearance_mm_with"] =
      r.has_with ? round1(r.with.controller.min_true_clearance_mm) : json(nullptr);
  row["min_true_clearance_mm_without"] =
      r.has_without ? round1(r.without.controller.min_true_clearance_mm) : json(nullptr);
  row["estops"] = r.has_with ? opt(r.with.watchdog.estops) : json(nullptr);
  row["speed_requests"] = r.has_with ? opt(r.with.watchdog.speed_requests) : json(nullptr);
  row["warnings"] = r.has_with ? opt(r.with.watchdog.warnings) : json(nullptr);
  row["false_stops"] = r.judgement.false_stops;
  row["verdict"] = to_string(r.judgement.verdict);
  row["reasons"] = r.judgement.reasons;
  if (r.has_with) row["with_watchdog"] = run_json(r.with);
  if (r.has_without) row["without_watchdog"] = run_json(r.without);
  return row;
}

/// The battery's totals, summed scenario by scenario.
struct Totals {
  std::uint64_t contacts_with = 0, false_stops = 0, dangerous = 0, with_contacts_without = 0;
  std::size_t pass = 0, fail = 0, error = 0, runs_with = 0, runs_without = 0;
  std::map<std::string, std::uint64_t> stops, slowdowns, controller_stops;
  std::uint64_t frozen = 0, over_period = 0, budget_samples = 0;

  Totals() {
    for (const auto& [k, text] : kCauses) stops[k] = slowdowns[k] = 0;
  }

  void add(const ScenarioResult& r) {
    if (r.scenario.danger) ++dangerous;
    if (r.has_with) ++runs_with;
    if (r.has_without) ++runs_without;
    if (r.has_with) contacts_with += r.with.controller.contacts.value_or(0);
    if (r.has_without && r.without.controller.contacts.value_or(0) > 0) ++with_contacts_without;
    false_stops += r.judgement.false_stops;
    if (r.has_with) {
      for (const auto& [k, n] : r.with.watchdog.stops_by_cause) stops[k] += n;
      for (const auto& [k, n] : r.with.watchdog.slowdowns_by_cause) slowdowns[k] += n;
      frozen += r.with.watchdog.frozen_alarms.value_or(0);
      over_period += r.with.watchdog.samples_over_period.value_or(0);
      budget_samples += r.with.watchdog.budget_exhausted_samples.value_or(0);
    }
    if (r.has_without && !r.without.controller.stop_reason.empty() &&
        r.without.controller.stop_reason != "none")
      ++controller_stops[r.without.controller.stop_reason];
    switch (r.judgement.verdict) {
      case Verdict::Pass:
        ++pass;
        break;
      case Verdict::Fail:
        ++fail;
        break;
      case Verdict::Error:
        ++error;
        break;
    }
  }
};

}  // namespace

json summary_json(const std::vector<ScenarioResult>& results, double wall_s,
                  const std::string& command) {
  json j;
  Totals t;
  json rows = json::array();
  for (const auto& r : results) {
    t.add(r);
    rows.push_back(scenario_row(r));
  }
  j["scenarios"] = results.size();
  j["dangerous_scenarios"] = t.dangerous;
  // A run kind that never happened (--no-watchdog, --no-baseline) is "not run", never 0.
  j["runs_with_watchdog"] = t.runs_with;
  j["runs_without_watchdog"] = t.runs_without;
  j["contacts_with_watchdog"] = t.runs_with > 0 ? json(t.contacts_with) : json("not run");
  j["scenarios_with_contacts_without_watchdog"] =
      t.runs_without > 0 ? json(t.with_contacts_without) : json("not run");
  j["false_stops"] = t.false_stops;
  // With the watchdog, all runs: its e-stops and slow-downs by cause (frozen_controller counts
  // alarms), samples past the state period and samples whose budget left a segment unproven.
  j["stops_by_cause"] = t.stops;
  j["slowdowns_by_cause"] = t.slowdowns;
  j["frozen_controller_alarms"] = t.frozen;
  j["samples_over_period"] = t.over_period;
  j["budget_exhausted_samples"] = t.budget_samples;
  j["controller_stops_without_watchdog"] = t.controller_stops;
  j["passed"] = t.pass;
  j["failed"] = t.fail;
  j["errors"] = t.error;
  j["wall_time_s"] = std::round(wall_s * 10.0) / 10.0;
  j["command"] = command;
  j["rows"] = rows;
  return j;
}

/// A JSON scalar as table text (strings without quotes).
static std::string plain(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

std::string summary_markdown(const std::vector<ScenarioResult>& results, double wall_s,
                             const std::string& command) {
  const json j = summary_json(results, wall_s, command);
  std::ostringstream o;
  o << "# Scenario battery summary\n\n"
    << "Command: `" << command << "` (wall time " << format_number(std::round(wall_s)) << " s)\n\n"
    << "| | |\n|---|---|\n"
    << "| scenarios | " << j["scenarios"] << " (" << j["dangerous_scenarios"] << " dangerous) |\n"
    << "| contacts with watchdog (cycles, all runs) | " << plain(j["contacts_with_watchdog"])
    << " |\n"
    << "| scenarios with contacts without watchdog | "
    << plain(j["scenarios_with_contacts_without_watchdog"]) << " |\n"
    << "| false stops (e-stops + slow-downs where nothing was in danger) | " << j["false_stops"]
    << " |\n"
    << "| verdicts | " << j["passed"] << " PASS, " << j["failed"] << " FAIL, " << j["errors"]
    << " ERROR |\n\n"
    << "## Stops and slow-downs by cause (runs with the watchdog)\n\n"
    << "| cause | e-stops | slow-downs |\n|---|---:|---:|\n";
  for (const auto& [k, text] : kCauses) {
    if (std::string(k) == "frozen_controller") {
      o << "| " << text << " (alarms) | " << j["frozen_controller_alarms"] << " | – |\n";
    } else {
      o << "| " << text << " | " << j["stops_by_cause"][k] << " | " << j["slowdowns_by_cause"][k]
        << " |\n";
    }
  }
  o << "\nSamples processed longer than the state period: " << j["samples_over_period"]
    << "; samples whose query budget left a segment unproven: " << j["budget_exhausted_samples"]
    << ".";
  if (!j["controller_stops_without_watchdog"].empty()) {
    o << " Without the watchdog, the controller's own stops:";
    bool first = true;
    for (const auto& [k, n] : j["controller_stops_without_watchdog"].items()) {
      o << (first ? " " : ", ") << k << " " << n;
      first = false;
    }
    o << ".";
  }
  o << "\n\n"
    << "| scenario | danger | speed | link | contacts with | contacts without | min clear. with "
       "[mm] | "
       "min clear. without [mm] | closest to d_low (with) | e-stops | speed req. | warnings | "
       "completed | verdict | "
       "run [s] |\n"
    << "|---|---|---|---|---:|---:|---:|---:|---|---:|---:|---:|---|---|---:|\n";
  for (const auto& r : results) {
    const Scenario& s = r.scenario;
    o << "| " << s.name << " | " << (s.danger ? "yes" : "no") << " | " << s.speed_label << " "
      << format_number(s.speed_pct) << "% | " << s.link_label
      << (r.has_with && r.with.load_processes > 0
              ? ", load " + std::to_string(r.with.load_processes)
              : std::string())
      << " | " << (r.has_with ? cell(r.with.controller.contacts) : "not run") << " | "
      << (r.has_without ? cell(r.without.controller.contacts) : "not run") << " | "
      << (r.has_with ? cell(r.with.controller.min_true_clearance_mm) : "–") << " | "
      << (r.has_without ? cell(r.without.controller.min_true_clearance_mm) : "–") << " | "
      << (r.has_with ? closest_cell(r.with) : "not run") << " | "
      << (r.has_with ? cell(r.with.watchdog.estops) : "–") << " | "
      << (r.has_with ? cell(r.with.watchdog.speed_requests) : "–") << " | "
      << (r.has_with ? cell(r.with.watchdog.warnings) : "–") << " | ";
    const RunOutcome* run = r.has_with ? &r.with : r.has_without ? &r.without : nullptr;
    o << (run && run->controller.program_completed
              ? (*run->controller.program_completed ? "yes" : "no")
              : "–")
      << " | " << to_string(r.judgement.verdict) << " | "
      << (r.has_with ? format_number(std::round(r.with.wall_s * 10) / 10) : "–") << " |\n";
  }
  bool stops_listed = false;
  for (const auto& r : results) {
    if (!r.has_with || r.with.watchdog.first_decision.empty()) continue;
    if (!stops_listed) o << "\n## First stop or slow-down per scenario\n\n";
    stops_listed = true;
    o << "- **" << r.scenario.name << "**: " << r.with.watchdog.first_decision << '\n';
  }
  bool any = false;
  for (const auto& r : results) {
    if (r.judgement.reasons.empty()) continue;
    if (!any) o << "\n## Why\n\n";
    any = true;
    o << "- **" << r.scenario.name << "** (" << to_string(r.judgement.verdict) << "): ";
    for (std::size_t i = 0; i < r.judgement.reasons.size(); ++i)
      o << (i ? "; " : "") << r.judgement.reasons[i];
    o << '\n';
  }
  return o.str();
}

std::string verdict_line(const ScenarioResult& r) {
  std::ostringstream o;
  o << to_string(r.judgement.verdict) << "  " << r.scenario.name
    << "  danger=" << (r.scenario.danger ? "yes" : "no");
  if (r.has_with) {
    o << "  with: contacts=" << cell(r.with.controller.contacts)
      << " min=" << cell(r.with.controller.min_true_clearance_mm) << "mm"
      << " estops=" << cell(r.with.watchdog.estops)
      << " speed_req=" << cell(r.with.watchdog.speed_requests)
      << " warn=" << cell(r.with.watchdog.warnings);
    if (!r.with.watchdog.first_decision.empty())
      o << "\n    first: " << r.with.watchdog.first_decision;
  }
  if (!r.has_with) o << "  with: not run";
  if (r.has_without)
    o << "  without: contacts=" << cell(r.without.controller.contacts)
      << " min=" << cell(r.without.controller.min_true_clearance_mm) << "mm";
  else
    o << "  without: not run";
  for (const auto& why : r.judgement.reasons) o << "\n    - " << why;
  return o.str();
}

}  // namespace vigil::scenario
