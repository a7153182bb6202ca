// Merges Google Benchmark JSON files into bench-results.json (headline figures + everything).
//
// usage: vigil-bench-merge OUT.json BENCH_JSON...
// Every input goes under "benchmarks".<file stem> as Google Benchmark wrote it; the geometry
// figures (scene_clearance_us, fcl_scene_clearance_us, ratio, per-pair) are lifted to the top.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

using nlohmann::json;

// {median, p99, mean} from the wall-clock counters, and "cpu" from the thread-CPU ones.
json figures(const json& b) {
  json f;
  for (const char* k : {"median", "p99", "mean"}) {
    if (b.contains(std::string(k) + "_us")) f[k] = b[std::string(k) + "_us"];
    if (b.contains("cpu_" + std::string(k) + "_us"))
      f["cpu"][k] = b["cpu_" + std::string(k) + "_us"];
  }
  return f;
}

double ratio(const json& slow, const json& fast, const char* k) {
  if (!slow.contains(k) || !fast.contains(k)) return 0.0;
  const double f = fast[k].get<double>();
  return f > 0 ? slow[k].get<double>() / f : 0.0;
}

// Least-squares slope of log(y) against log(x): the growth exponent (y ~ x^k). NaN with fewer
// than two usable points.
double log_slope(const std::vector<std::pair<double, double>>& xy) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& [x, y] : xy) {
    if (!(x > 0) || !(y > 0)) continue;
    const double lx = std::log(x), ly = std::log(y);
    n += 1;
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  const double den = n * sxx - sx * sx;
  return n >= 2 && den > 0 ? (n * sxy - sx * sy) / den : std::nan("");
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// Exponents of one series (rows with "bodies", "pairs" and the timing figures).
json exponents(const json& rows) {
  json e;
  for (const char* x : {"pairs", "bodies"}) {
    for (const auto& [label, path] : std::vector<std::pair<std::string, std::vector<std::string>>>{
             {"median", {"median"}}, {"mean", {"mean"}}, {"cpu_median", {"cpu", "median"}}}) {
      std::vector<std::pair<double, double>> xy;
      for (const auto& r : rows) {
        const json* v = &r;
        for (const auto& k : path) v = v->contains(k) ? &(*v)[k] : nullptr;
        if (v != nullptr && v->is_number()) xy.emplace_back(r.value(x, 0.0), v->get<double>());
        if (v == nullptr) break;
      }
      e[std::string("vs_") + x][label] = number_or_null(log_slope(xy));
    }
  }
  return e;
}

// bench_scale: the cost-against-size tables and their fitted exponents (docs/geometry.md).
json scale_section(const json& benches) {
  json clearance = json::object(), watchdog = json::object();
  for (const auto& b : benches) {
    const std::string n = b.value("name", "");
    // scale_clearance_<impl>/<bodies>/iterations:N
    for (const char* impl : {"ours", "fcl"}) {
      const std::string pre = std::string("scale_clearance_") + impl + "/";
      if (n.rfind(pre, 0) != 0) continue;
      const std::string bodies = n.substr(pre.size(), n.find('/', pre.size()) - pre.size());
      json& row = clearance[bodies];
      row["bodies"] = b.value("bodies", 0.0);
      row["pairs"] = b.value("pairs", 0.0);
      if (std::string(impl) == "ours") {
        row["pairs_after_sphere"] = b.value("pairs_after_sphere", 0.0);
        row["exact_pairs_per_query"] = b.value("exact_pairs_per_query", 0.0);
      } else {
        row["fcl_distance_calls_per_query"] = b.value("exact_pairs_per_query", 0.0);
      }
      row[impl] = figures(b);
    }
    // scale_watchdog/bodies:B/horizon:H/robots:R/iterations:N
    if (n.rfind("scale_watchdog/", 0) == 0) {
      const int h = static_cast<int>(b.value("horizon_factor", 0.0));
      const int r = static_cast<int>(b.value("robots", 0.0));
      const std::string series = "horizon_x" + std::to_string(h) + "_robots_" + std::to_string(r);
      json row = figures(b);
      for (const char* k :
           {"bodies", "pairs", "robots", "horizon_factor", "horizon_s", "queries_per_sample",
            "path_points", "budget_exhausted_pct", "max_us"}) {
        if (b.contains(k)) row[k] = b[k];
      }
      watchdog[series].push_back(row);
    }
  }
  if (clearance.empty() && watchdog.empty()) return nullptr;
  json out;
  json rows = json::array();
  for (auto& [k, v] : clearance.items()) {
    if (v.contains("ours") && v.contains("fcl")) {
      v["speedup_vs_fcl"] = {{"median", ratio(v["fcl"], v["ours"], "median")},
                             {"p99", ratio(v["fcl"], v["ours"], "p99")}};
    }
    rows.push_back(v);
  }
  std::sort(rows.begin(), rows.end(), [](const json& a, const json& b) {
    return a.value("bodies", 0.0) < b.value("bodies", 0.0);
  });
  out["clearance"] = rows;
  json ours = json::array(), fcl = json::array();
  for (const auto& r : rows) {
    for (auto [impl, list] : {std::pair<const char*, json*>{"ours", &ours}, {"fcl", &fcl}}) {
      if (!r.contains(impl)) continue;
      json f = r[impl];
      f["bodies"] = r["bodies"];
      f["pairs"] = r["pairs"];
      list->push_back(f);
    }
  }
  out["exponents"]["clearance_ours"] = exponents(ours);
  out["exponents"]["clearance_fcl"] = exponents(fcl);
  for (auto& [series, list] : watchdog.items()) {
    std::sort(list.begin(), list.end(), [](const json& a, const json& b) {
      return a.value("bodies", 0.0) < b.value("bodies", 0.0);
    });
    out["exponents"]["watchdog_" + series] = exponents(list);
  }
  out["watchdog"] = watchdog;
  out["fit"] =
      "least-squares slope of log(time) against log(pairs) and log(bodies) over the cells of one "
      "series";
  return out;
}

void print_scale(const json& s) {
  std::printf("scale: whole-scene clearance (median us, wall / thread CPU)\n");
  for (const auto& r : s["clearance"]) {
    std::printf("  %4.0f bodies %6.0f pairs (%7.1f after sphere, %5.1f exact)",
                r.value("bodies", 0.0), r.value("pairs", 0.0), r.value("pairs_after_sphere", 0.0),
                r.value("exact_pairs_per_query", 0.0));
    for (const char* impl : {"ours", "fcl"}) {
      if (!r.contains(impl)) continue;
      std::printf("  %s %8.2f / %8.2f", impl, r[impl].value("median", 0.0),
                  r[impl].contains("cpu") ? r[impl]["cpu"].value("median", 0.0) : 0.0);
    }
    std::printf("\n");
  }
  std::printf("scale: watchdog per sample (median / p99 / max us, wall)\n");
  for (const auto& [series, list] : s["watchdog"].items()) {
    for (const auto& r : list) {
      std::printf(
          "  %-22s %4.0f bodies %6.0f pairs  %9.1f / %9.1f / %9.1f  queries %5.1f  horizon %.2f "
          "s\n",
          series.c_str(), r.value("bodies", 0.0), r.value("pairs", 0.0), r.value("median", 0.0),
          r.value("p99", 0.0), r.value("max_us", 0.0), r.value("queries_per_sample", 0.0),
          r.value("horizon_s", 0.0));
    }
  }
  std::printf("scale: growth exponents (time ~ x^k; median wall, thread CPU)\n");
  for (const auto& [name, e] : s["exponents"].items()) {
    const auto v = [&](const char* x, const char* k) {
      const json& j = e[std::string("vs_") + x][k];
      return j.is_number() ? j.get<double>() : std::nan("");
    };
    std::printf("  %-34s vs pairs %5.2f / %5.2f   vs bodies %5.2f / %5.2f\n", name.c_str(),
                v("pairs", "median"), v("pairs", "cpu_median"), v("bodies", "median"),
                v("bodies", "cpu_median"));
  }
}

}  // namespace

// bench_jitter: the controller loop's wake-up beside the raw clock_nanosleep loop of the same run,
// and their ratio (issue 15: p99.9 with DDS active within 2x of the raw loop, 0 overruns).
json jitter_section(const json& benches) {
  json out = json::object();
  for (const auto& [key, prefix] : std::vector<std::pair<const char*, std::string>>{
           {"raw_clock_nanosleep", "BM_RawClockNanosleep/"},
           {"controller_alone", "BM_ControllerJitter/"},
           {"controller_with_watchdog", "BM_ControllerJitterWithWatchdog/"}}) {
    for (const auto& b : benches) {
      if (b.value("name", "").rfind(prefix, 0) != 0 || b.contains("error_occurred")) continue;
      json f;
      for (const char* k : {"wake_p50_us", "wake_p99_us", "wake_p999_us", "wake_max_us", "overruns",
                            "cycles", "duration_s", "sched_fifo", "rtt_p50_us", "rtt_p99_us",
                            "heartbeats_received", "states_received", "witness_wake_p99_us",
                            "witness_wake_p999_us", "witness_wake_max_us", "witness_overruns"}) {
        if (b.contains(k)) f[k] = b[k];
      }
      out[key] = f;
    }
  }
  if (!out.contains("raw_clock_nanosleep") || !out.contains("controller_with_watchdog")) {
    return out;
  }
  const json& raw = out["raw_clock_nanosleep"];
  const json& dds = out["controller_with_watchdog"];
  json r;
  for (const char* k : {"wake_p50_us", "wake_p99_us", "wake_p999_us", "wake_max_us"}) {
    r[k] = number_or_null(ratio(dds, raw, k));
  }
  out["ratio_with_watchdog_vs_raw"] = r;
  // Against the witness: the raw loop that ran beside the pair, the same moments, DDS active.
  if (dds.contains("witness_wake_p999_us")) {
    json wr;
    for (const char* k : {"wake_p99_us", "wake_p999_us", "wake_max_us"}) {
      const std::string wk = std::string("witness_") + k;
      const double base = dds.value(wk, 0.0);
      wr[k] = number_or_null(base > 0 ? dds.value(k, 0.0) / base : 0.0);
    }
    out["ratio_with_watchdog_vs_witness"] = wr;
  }
  const double p999 = ratio(dds, raw, "wake_p999_us");
  const double overruns = dds.value("overruns", 0.0);
  out["target"] = {{"p999_ratio_max", 2.0},
                   {"p999_ratio", number_or_null(p999)},
                   {"overruns_with_watchdog", overruns},
                   {"duration_s", dds.value("duration_s", 0.0)},
                   {"met", p999 > 0 && p999 <= 2.0 && overruns == 0}};
  return out;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s OUT.json BENCH_JSON...\n", argv[0]);
    return 2;
  }
  json out;
  out["command"] = "./vigil bench (tests/bench/run.sh)";
  out["benchmarks"] = json::object();
  for (int i = 2; i < argc; ++i) {
    const std::filesystem::path p(argv[i]);
    std::ifstream in(p);
    json j;
    try {
      in >> j;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "vigil-bench-merge: %s: not valid JSON (%s)\n", argv[i], e.what());
      return 1;
    }
    const std::string name = p.stem().string();
    out["benchmarks"][name] = j.value("benchmarks", json::array());
    if (j.contains("context") && !out.contains("host")) {
      const auto& c = j["context"];
      out["date"] = c.value("date", "");
      out["host"] = {{"host_name", c.value("host_name", "")},
                     {"num_cpus", c.value("num_cpus", 0)},
                     {"mhz_per_cpu", c.value("mhz_per_cpu", 0)},
                     {"cpu_scaling_enabled", c.value("cpu_scaling_enabled", false)},
                     {"library_build_type", c.value("library_build_type", "")}};
    }
  }
  if (out["benchmarks"].contains("bench_geometry")) {
    const json& g = out["benchmarks"]["bench_geometry"];
    // Google Benchmark names carry the fixed iteration count as a suffix.
    const auto named = [&](const std::string& prefix) -> const json* {
      for (const auto& b : g) {
        const std::string n = b.value("name", "");
        if (n == prefix || n.rfind(prefix + "/", 0) == 0) return &b;
      }
      return nullptr;
    };
    const json* ours = named("scene_clearance_ours");
    const json* fcl = named("scene_clearance_fcl");
    if (ours != nullptr) out["scene_clearance_us"] = figures(*ours);
    if (fcl != nullptr) out["fcl_scene_clearance_us"] = figures(*fcl);
    if (const json* b = named("scene_clearance_fcl_indep"))
      out["fcl_indep_scene_clearance_us"] = figures(*b);
    if (const json* b = named("scene_clearance_ours_smooth"))
      out["scene_clearance_smooth_us"] = figures(*b);
    if (const json* b = named("scene_clearance_fcl_smooth"))
      out["fcl_scene_clearance_smooth_us"] = figures(*b);
    if (ours != nullptr && fcl != nullptr) {
      out["scene_speedup_vs_fcl"] = {{"median", ratio(*fcl, *ours, "median_us")},
                                     {"p99", ratio(*fcl, *ours, "p99_us")},
                                     {"mean", ratio(*fcl, *ours, "mean_us")},
                                     {"cpu_median", ratio(*fcl, *ours, "cpu_median_us")},
                                     {"cpu_p99", ratio(*fcl, *ours, "cpu_p99_us")}};
      // The tail told apart: configurations in collision (the default request computes the
      // depths, FCL's callback stops at the first contact) and clear ones (the same question).
      if (ours->contains("clear_p99_us") && fcl->contains("clear_p99_us")) {
        const auto cls = [&](const char* k) {
          return json{{"ours", ours->value(k, 0.0)},
                      {"fcl", fcl->value(k, 0.0)},
                      {"speedup", ratio(*fcl, *ours, k)}};
        };
        out["scene_by_class"] = {{"collision_fraction", ours->value("collision_fraction", 0.0)},
                                 {"clear_median_us", cls("clear_median_us")},
                                 {"clear_p99_us", cls("clear_p99_us")},
                                 {"collision_median_us", cls("collision_median_us")},
                                 {"collision_p99_us", cls("collision_p99_us")},
                                 {"clear_exact_per_query", cls("clear_exact_per_query")},
                                 {"collision_exact_per_query", cls("collision_exact_per_query")}};
      }
      out["scene"] = {{"bodies", ours->value("bodies", 0.0)},
                      {"pairs", ours->value("pairs", 0.0)},
                      {"configs", ours->value("configs", 0.0)},
                      {"exact_pairs_per_query", ours->value("exact_pairs_per_query", 0.0)},
                      {"fcl_distance_calls_per_query", fcl->value("exact_pairs_per_query", 0.0)}};
      // The target holds only if it holds on both clocks (a busy machine skews the wall clock).
      const double med = std::max(ours->value("median_us", 1e9), ours->value("cpu_median_us", 0.0));
      double speed = ratio(*fcl, *ours, "median_us");
      if (ours->contains("cpu_median_us"))
        speed = std::min(speed, ratio(*fcl, *ours, "cpu_median_us"));
      out["target"] = {{"median_us_max", 20.0},
                       {"speedup_min", 3.0},
                       {"median_us", med},
                       {"speedup", speed},
                       {"met", med < 20.0 && speed >= 3.0}};
    }
    // The same question FCL's manager answers (minimum distance, stop at the first contact, no
    // depth): ClearanceRequest{stop_below = 0, penetration = false}, side by side.
    if (const json* b = named("scene_clearance_ours_first_contact")) {
      out["scene_clearance_first_contact_us"] = figures(*b);
      if (fcl != nullptr) {
        out["scene_first_contact_speedup_vs_fcl"] = {
            {"median", ratio(*fcl, *b, "median_us")},
            {"p99", ratio(*fcl, *b, "p99_us")},
            {"cpu_median", ratio(*fcl, *b, "cpu_median_us")},
            {"cpu_p99", ratio(*fcl, *b, "cpu_p99_us")}};
      }
    }
    json pairs = json::object();
    for (const auto& b : g) {
      const std::string n = b.value("name", "");
      if (n.rfind("pair_", 0) != 0) continue;
      // pair_<impl>/<vertices>/iterations:N
      const auto s1 = n.find('/');
      if (s1 == std::string::npos) continue;
      const auto s2 = n.find('/', s1 + 1);
      const std::string impl = n.substr(5, s1 - 5);
      const std::string verts =
          n.substr(s1 + 1, s2 == std::string::npos ? std::string::npos : s2 - s1 - 1);
      pairs["hull_" + verts][impl] = figures(b);
    }
    for (auto& [k, v] : pairs.items()) {
      if (v.contains("ours") && v.contains("fcl_libccd")) {
        v["speedup_vs_fcl_libccd"] = ratio(v["fcl_libccd"], v["ours"], "median");
      }
      if (v.contains("ours") && v.contains("fcl_indep")) {
        v["speedup_vs_fcl_indep"] = ratio(v["fcl_indep"], v["ours"], "median");
      }
    }
    out["pair_distance_us"] = pairs;
  }
  // The watchdog's per-sample work over the battery's scenarios (bench_watchdog, virtual time).
  if (out["benchmarks"].contains("bench_watchdog")) {
    for (const auto& b : out["benchmarks"]["bench_watchdog"]) {
      if (b.value("name", "").rfind("watchdog_sample", 0) != 0) continue;
      const auto v = [&](const char* k) { return b.value(k, 0.0); };
      out["watchdog_sample_us"] = {
          {"median", v("median_us")},
          {"p99", v("p99_us")},
          {"max", v("max_us")},
          {"cpu",
           {{"median", v("cpu_median_us")}, {"p99", v("cpu_p99_us")}, {"max", v("cpu_max_us")}}},
          // Per sample the least CPU over the passes (identical work each pass), then p99/max.
          {"cpu_least_of_passes",
           {{"passes", v("passes")},
            {"p99", v("cpu_least_p99_us")},
            {"max", v("cpu_least_max_us")}}}};
      out["watchdog_workload"] = {{"scenarios", v("scenarios")},
                                  {"samples", v("samples")},
                                  {"queries_p50", v("queries_p50")},
                                  {"queries_p99", v("queries_p99")},
                                  {"queries_max", v("queries_max")},
                                  {"contacts_with", v("contacts_with")},
                                  {"replay_mismatches", v("replay_mismatches")}};
      // Issue 15: p99 under 250 us and max under 1 ms. Judged on the thread-CPU clock (the work;
      // the wall clock of a shared machine adds preemption), the wall figures beside it.
      out["watchdog_target"] = {{"p99_us_max", 250.0},
                                {"max_us_max", 1000.0},
                                {"cpu_p99_us", v("cpu_p99_us")},
                                {"cpu_max_us", v("cpu_max_us")},
                                {"met", v("cpu_p99_us") < 250.0 && v("cpu_max_us") < 1000.0},
                                {"cpu_least_p99_us", v("cpu_least_p99_us")},
                                {"cpu_least_max_us", v("cpu_least_max_us")},
                                {"met_by_least_of_passes",
                                 v("cpu_least_p99_us") < 250.0 && v("cpu_least_max_us") < 1000.0}};
    }
  }
  if (out["benchmarks"].contains("bench_jitter")) {
    out["controller_wake_us"] = jitter_section(out["benchmarks"]["bench_jitter"]);
  }
  if (out["benchmarks"].contains("bench_scale")) {
    json sc = scale_section(out["benchmarks"]["bench_scale"]);
    if (!sc.is_null()) out["scale"] = sc;
  }
  // One-screen summary.
  const auto show = [&](const char* label, const char* key) {
    if (!out.contains(key)) return;
    const auto& f = out[key];
    std::printf("%-34s median %9.2f us   p99 %9.2f us", label, f.value("median", 0.0),
                f.value("p99", 0.0));
    if (f.contains("cpu")) {
      std::printf("   (thread CPU: median %.2f, p99 %.2f)", f["cpu"].value("median", 0.0),
                  f["cpu"].value("p99", 0.0));
    }
    std::printf("\n");
  };
  show("scene clearance, ours", "scene_clearance_us");
  show("scene clearance, FCL (libccd)", "fcl_scene_clearance_us");
  show("scene clearance, FCL (indep)", "fcl_indep_scene_clearance_us");
  show("scene clearance, first contact", "scene_clearance_first_contact_us");
  show("watchdog per state sample", "watchdog_sample_us");
  if (out.contains("watchdog_sample_us")) {
    const auto& w = out["watchdog_sample_us"];
    const json least = w.value("cpu_least_of_passes", json::object());
    std::printf("%-34s max %9.2f us (thread CPU %.2f); least of %.0f passes: p99 %.2f, max %.2f\n",
                "watchdog per state sample", w.value("max", 0.0),
                w.value("cpu", json::object()).value("max", 0.0), least.value("passes", 0.0),
                least.value("p99", 0.0), least.value("max", 0.0));
  }
  if (out.contains("scene_speedup_vs_fcl")) {
    std::printf("%-34s median %9.2fx   p99 %9.2fx\n", "speed-up vs FCL",
                out["scene_speedup_vs_fcl"].value("median", 0.0),
                out["scene_speedup_vs_fcl"].value("p99", 0.0));
  }
  if (out.contains("controller_wake_us") &&
      out["controller_wake_us"].contains("controller_with_watchdog")) {
    const auto& cw = out["controller_wake_us"]["controller_with_watchdog"];
    std::printf("%-34s p99.9 %.0f us, max %.0f us, %.0f overruns; witness p99.9 %.0f, max %.0f\n",
                "controller wake-up with watchdog", cw.value("wake_p999_us", 0.0),
                cw.value("wake_max_us", 0.0), cw.value("overruns", 0.0),
                cw.value("witness_wake_p999_us", 0.0), cw.value("witness_wake_max_us", 0.0));
  }
  if (out.contains("scene_by_class")) {
    const auto& c = out["scene_by_class"];
    std::printf("%-34s clear p99 %.2fx, in collision p99 %.2fx (%.1f %% of configurations)\n",
                "speed-up vs FCL by class", c["clear_p99_us"].value("speedup", 0.0),
                c["collision_p99_us"].value("speedup", 0.0),
                100.0 * c.value("collision_fraction", 0.0));
  }
  if (out.contains("scene_first_contact_speedup_vs_fcl")) {
    std::printf("%-34s median %9.2fx   p99 %9.2fx\n", "first-contact speed-up vs FCL",
                out["scene_first_contact_speedup_vs_fcl"].value("median", 0.0),
                out["scene_first_contact_speedup_vs_fcl"].value("p99", 0.0));
  }
  if (out.contains("pair_distance_us")) {
    for (const auto& [k, v] : out["pair_distance_us"].items()) {
      std::printf("pair %-10s", k.c_str());
      for (const char* impl :
           {"ours", "ours_warm", "fcl_libccd", "fcl_indep", "ccd_gjk_intersect"}) {
        if (v.contains(impl)) std::printf("  %s %.2f", impl, v[impl].value("median", 0.0));
      }
      std::printf("  (median us)\n");
    }
  }
  if (out.contains("scale")) print_scale(out["scale"]);
  std::ofstream o(argv[1]);
  if (!o) {
    std::fprintf(stderr, "vigil-bench-merge: cannot write %s\n", argv[1]);
    return 1;
  }
  o << out.dump(2) << "\n";
  return 0;
}
