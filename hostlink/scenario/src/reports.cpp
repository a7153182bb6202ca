// Reading the controller's and the watchdog's JSON reports (tolerant of missing fields).
#include "vigil/scenario/reports.hpp"

#include "vigil/core/text_file.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

namespace vigil::scenario {
namespace {

using json = nlohmann::json;

const json* find(const json& j, std::initializer_list<const char*> path) {
  const json* cur = &j;
  for (const char* k : path) {
    if (!cur->is_object()) return nullptr;
    const auto it = cur->find(k);
    if (it == cur->end()) return nullptr;
    cur = &*it;
  }
  return cur;
}

std::optional<double> num(const json& j, std::initializer_list<const char*> path) {
  const json* v = find(j, path);
  if (v == nullptr || !v->is_number()) return std::nullopt;
  return v->get<double>();
}

std::optional<std::uint64_t> count(const json& j, std::initializer_list<const char*> path) {
  const json* v = find(j, path);
  if (v == nullptr) return std::nullopt;
  if (v->is_number_unsigned() || v->is_number_integer())
    return static_cast<std::uint64_t>(std::max<std::int64_t>(0, v->get<std::int64_t>()));
  if (v->is_number()) return static_cast<std::uint64_t>(std::max(0.0, v->get<double>()));
  // {"count": n} or {"total": n} objects
  if (v->is_object()) {
    if (auto c = count(*v, {"count"})) return c;
    if (auto c = count(*v, {"total"})) return c;
  }
  return std::nullopt;
}

std::string str(const json& j, std::initializer_list<const char*> path) {
  const json* v = find(j, path);
  if (v == nullptr) return {};
  if (v->is_string()) return v->get<std::string>();
  if (v->is_null()) return {};
  return v->dump();
}

Result<json, ScenarioErr> read_json(const std::filesystem::path& file, bool& present) {
  std::error_code ec;
  present = std::filesystem::is_regular_file(file, ec);
  if (!present) return json::object();
  auto text = read_text_file(file, kMaxCsvFileBytes);
  if (!text) return ScenarioErr{ScenarioError::Parse, text.error().message};
  try {
    return json::parse(*text);
  } catch (const json::exception& e) {
    return ScenarioErr{ScenarioError::Parse, file.string() + ": not valid JSON: " + e.what()};
  }
}

}  // namespace

const char* to_string(Verdict v) noexcept {
  switch (v) {
    case Verdict::Pass:
      return "PASS";
    case Verdict::Fail:
      return "FAIL";
    case Verdict::Error:
      return "ERROR";
  }
  return "?";
}

ControllerReport parse_controller_report(const json& j) {
  ControllerReport r;
  r.present = true;
  r.raw = j;
  r.cycles = count(j, {"cycles"}).value_or(0);
  r.period_ms = num(j, {"period_ms"}).value_or(16.0);
  if (const json* v = find(j, {"virtual_time"}); v != nullptr && v->is_boolean())
    r.virtual_time = v->get<bool>();
  r.final_mode = str(j, {"final_mode"});
  r.stop_reason = str(j, {"stop_reason"});
  if (const json* v = find(j, {"program_completed"}); v != nullptr && v->is_boolean())
    r.program_completed = v->get<bool>();
  r.monitor_speed_min = num(j, {"monitor_speed_min"});
  r.contacts = count(j, {"contacts"});
  r.min_true_clearance_mm = num(j, {"min_true_clearance_mm"});
  r.min_true_clearance_pair = str(j, {"min_true_clearance_pair"});
  r.degradations = count(j, {"degradations"});
  r.heartbeats_received = count(j, {"heartbeats_received"});
  r.overruns = count(j, {"overruns"});
  r.heap_allocations_after_init = count(j, {"heap_allocations_after_init"});
  r.estop_time_s = num(j, {"estop_time_s"});
  return r;
}

WatchdogReport parse_watchdog_report(const json& j) {
  WatchdogReport r;
  r.present = true;
  r.raw = j;
  r.states_received = count(j, {"states_received"});
  r.states_lost = count(j, {"states_lost"});
  // The monitor's counters may sit at the top level or under "monitor".
  const json& m = find(j, {"monitor"}) != nullptr ? *find(j, {"monitor"}) : j;
  r.warnings = count(j, {"warnings"});
  if (!r.warnings) r.warnings = count(m, {"warnings"});
  r.speed_requests = count(j, {"speed_requests"});
  if (!r.speed_requests) r.speed_requests = count(m, {"speed_requests"});
  r.estops = count(j, {"estops"});
  if (!r.estops) r.estops = count(m, {"estops"});
  r.min_predicted_clearance_mm = num(j, {"min_predicted_clearance_mm"});
  if (!r.min_predicted_clearance_mm)
    r.min_predicted_clearance_mm = num(m, {"min_predicted_clearance_mm"});
  r.query_us_p99 = num(j, {"query_us", "p99"});
  if (!r.query_us_p99) r.query_us_p99 = num(m, {"query_us", "p99"});
  r.query_us_max = num(j, {"query_us", "max"});
  if (!r.query_us_max) r.query_us_max = num(m, {"query_us", "max"});
  r.rtt_us_p99 = num(j, {"rtt_us", "p99"});
  const auto causes = [&](const char* key, std::map<std::string, std::uint64_t>& out) {
    const json* o = find(j, {key});
    if (o == nullptr || !o->is_object()) return;
    for (const auto& [k, v] : o->items())
      if (v.is_number()) out[k] = static_cast<std::uint64_t>(std::max(0.0, v.get<double>()));
  };
  causes("stops_by_cause", r.stops_by_cause);
  causes("slowdowns_by_cause", r.slowdowns_by_cause);
  r.frozen_alarms = count(j, {"frozen_controller_alarms"});
  r.samples_over_period = count(j, {"samples_over_period"});
  r.sample_ms_max = num(j, {"sample_ms_max"});
  r.budget_exhausted_samples = count(m, {"budget_exhausted_samples"});
  if (const json* d = find(j, {"decisions"}); d != nullptr && d->is_array()) {
    const json* pick = nullptr;
    for (const auto& e : *d)
      if (e.is_object() && str(e, {"kind"}) == "e-stop") {
        pick = &e;
        break;
      }
    if (pick == nullptr && !d->empty() && d->front().is_object()) pick = &d->front();
    if (pick != nullptr) {
      char b[320];
      const auto n = [&](const char* k) { return num(*pick, {k}).value_or(std::nan("")); };
      std::snprintf(
          b, sizeof b, "%s %s %s now %.1f mm predicted >= %.1f mm (d_low %.1f) at t=%.2f s",
          str(*pick, {"kind"}).c_str(), str(*pick, {"cause"}).c_str(), str(*pick, {"pair"}).c_str(),
          n("now_mm"), n("predicted_mm"), n("d_low_mm"), n("time_s"));
      r.first_decision = b;
    }
  }
  return r;
}

Result<ControllerReport, ScenarioErr> read_controller_report(const std::filesystem::path& file) {
  bool present = false;
  auto j = read_json(file, present);
  if (!j) return j.error();
  if (!present) return ControllerReport{};
  return parse_controller_report(*j);
}

Result<WatchdogReport, ScenarioErr> read_watchdog_report(const std::filesystem::path& file) {
  bool present = false;
  auto j = read_json(file, present);
  if (!j) return j.error();
  if (!present) return WatchdogReport{};
  return parse_watchdog_report(*j);
}

}  // namespace vigil::scenario
