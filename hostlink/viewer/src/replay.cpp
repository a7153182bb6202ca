// The replay feed: a scenario run folder's controller and watchdog traces, played in time.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>

#include "vigil/core/parse_number.hpp"
#include "vigil/protocol/parse_enum.hpp"
#include "vigil/text/csv.hpp"
#include "vigil/viewer/feed.hpp"

namespace vigil::viewer {
namespace {

constexpr double kDeg = M_PI / 180.0;
/// Pushes at most this often while playing (the live state period).
constexpr std::int64_t kPushEveryNs = 32'000'000;

Error<ViewerError> bad(const std::string& what) { return {ViewerError::BadInput, what}; }

/// Column `name` as numbers; every cell must be a number (empty allowed when `optional_cells`).
Result<std::vector<double>, Error<ViewerError>> numbers(const text::CsvTable& t,
                                                        const std::string& file, const char* name,
                                                        bool optional_cells = false) {
  const int c = t.column({name});
  if (c < 0) return bad(file + ": no column '" + name + "'");
  std::vector<double> v = t.numbers(c);
  for (std::size_t r = 0; r < v.size(); ++r) {
    if (std::isfinite(v[r])) continue;
    // The watchdog trace writes "not known" as an empty cell or as nan.
    const std::string& cell = t.rows[r][static_cast<std::size_t>(c)];
    if (optional_cells && (cell.empty() || cell == "nan" || cell == "-nan")) continue;
    return bad(file + ": data row " + std::to_string(r + 1) + ", column '" + name + "': '" +
               t.rows[r][static_cast<std::size_t>(c)] + "' is not a number");
  }
  return v;
}

std::uint8_t cause_code(const std::string& s) {
  static const char* const names[] = {
      "",           "predicted_violation", "unproven_within_budget", "query_failed",
      "link_fault", "frozen_controller"};
  for (std::uint8_t i = 0; i <= wire::kDiagCauseMax; ++i)
    if (s == names[i]) return i;
  return 0;
}

class ReplayFeed final : public Feed {
 public:
  explicit ReplayFeed(const cell::CellModel& cell) : witness_(cell) {}

  Status<Error<ViewerError>> load(const std::filesystem::path& dir) {
    const std::string cfile = (dir / "trace.csv").string();
    if (!std::filesystem::is_regular_file(cfile)) {
      return bad(dir.string() +
                 ": not a run folder (no trace.csv; docs/scenarios.md lists a run folder's files)");
    }
    auto ct = text::read_csv(cfile);
    if (!ct) return bad(ct.error().message);
    const text::CsvTable& c = *ct;
    if (c.rows.empty()) return bad(cfile + ": no data rows");
    if (c.rows.size() > kViewerMaxReplayRows) {
      return bad(cfile + ": " + std::to_string(c.rows.size()) +
                 " rows, more than kViewerMaxReplayRows = " + std::to_string(kViewerMaxReplayRows));
    }
    std::size_t dof = 0;
    while (dof < kMaxJoints && c.column({("q" + std::to_string(dof + 1) + "_deg").c_str()}) >= 0)
      ++dof;
    if (dof == 0) return bad(cfile + ": no joint columns (q1_deg ...)");
    std::vector<std::vector<double>> q(dof), qc(dof);
    for (std::size_t j = 0; j < dof; ++j) {
      auto a = numbers(c, cfile, ("q" + std::to_string(j + 1) + "_deg").c_str());
      if (!a) return a.error();
      q[j] = std::move(*a);
      auto b = numbers(c, cfile, ("q" + std::to_string(j + 1) + "_cmd_deg").c_str());
      if (!b) return b.error();
      qc[j] = std::move(*b);
    }
    const char* num_cols[] = {
        "time_s",          "cycle",           "tool_x_mm",        "tool_y_mm",        "tool_z_mm",
        "monitor_cmd_pct", "monitor_eff_pct", "heartbeat_scale",  "heartbeat_age_ms", "beep_level",
        "estop",           "moving",          "instructions_done"};
    std::vector<std::vector<double>> n;
    for (const char* name : num_cols) {
      auto a = numbers(c, cfile, name);
      if (!a) return a.error();
      n.push_back(std::move(*a));
    }
    const int mode_c = c.column({"mode"}), sup_c = c.column({"supervision"}),
              stop_c = c.column({"stop_reason"});
    if (mode_c < 0 || sup_c < 0 || stop_c < 0)
      return bad(cfile + ": no column 'mode', 'supervision' or 'stop_reason'");
    for (std::size_t r = 0; r < c.rows.size(); ++r) {
      wire::RobotState s;
      times_.push_back(n[0][r]);
      if (r > 0 && times_[r] < times_[r - 1]) {
        return bad(cfile + ": data row " + std::to_string(r + 1) + ": time_s goes back in time");
      }
      s.cycle = static_cast<std::uint64_t>(std::max(0.0, n[1][r]));
      s.seq = static_cast<std::uint32_t>(r + 1);
      s.dof = static_cast<std::uint8_t>(dof);
      for (std::size_t j = 0; j < dof; ++j) {
        s.q_meas_rad[j] = q[j][r] * kDeg;
        s.q_cmd_rad[j] = qc[j][r] * kDeg;
      }
      s.tool_p_m = {n[2][r] / 1e3, n[3][r] / 1e3, n[4][r] / 1e3};
      s.monitor_speed_cmd_pct = n[5][r];
      s.monitor_speed_eff_pct = n[6][r];
      s.heartbeat_scale = n[7][r];
      s.heartbeat_age_ns = static_cast<std::int64_t>(n[8][r] * 1e6);
      s.beep_level = static_cast<std::uint8_t>(std::clamp(n[9][r], 0.0, 10.0));
      s.estop_latched = n[10][r] != 0.0;
      s.moving = n[11][r] != 0.0;
      s.instructions_done = static_cast<std::uint32_t>(std::max(0.0, n[12][r]));
      s.mode = c.rows[r][static_cast<std::size_t>(mode_c)] == "MANUAL" ? wire::Mode::Manual
                                                                       : wire::Mode::Auto;
      const std::string row = cfile + ": data row " + std::to_string(r + 1);
      const auto sup = protocol::parse_enum<wire::Supervision>(
          c.rows[r][static_cast<std::size_t>(sup_c)], row + ", column 'supervision'");
      if (!sup) return bad(sup.error().message);
      const auto stop = protocol::parse_enum<wire::StopReason>(
          c.rows[r][static_cast<std::size_t>(stop_c)], row + ", column 'stop_reason'");
      if (!stop) return bad(stop.error().message);
      s.supervision = *sup;
      s.stop_reason = *stop;
      states_.push_back(s);
    }
    if (const int tc = c.column({"true_clearance_mm"}); tc >= 0) true_mm_ = c.numbers(tc);
    return load_watchdog(dir / "watchdog-trace.csv");
  }

  // Nobody watching, nothing played: the clock starts with the first client.
  void on_client() override {
    if (started_) return;
    started_ = true;
    playing_ = true;
    force_ = true;
  }

  void poll(std::int64_t now_ns, std::vector<std::string>& out) override {
    if (last_ns_ == 0) last_ns_ = now_ns;
    if (playing_ && started_) {
      t_ += static_cast<double>(now_ns - last_ns_) * 1e-9 * speed_;
      if (t_ >= times_.back()) {
        t_ = times_.back();
        playing_ = false;
      }
    }
    last_ns_ = now_ns;
    const std::size_t i = index_at(t_);
    if (i != shown_ && (force_ || now_ns - pushed_ns_ >= kPushEveryNs)) {
      shown_ = i;
      pushed_ns_ = now_ns;
      force_ = false;
      latest_ = message(i).dump();
      out.push_back(latest_);
      ++pushed_;
    }
  }

  [[nodiscard]] std::string latest() const override { return latest_; }

  Status<Error<ViewerError>> command(const nlohmann::json& cmd, std::int64_t) override {
    if (!cmd.is_object() || !cmd.contains("cmd") || !cmd["cmd"].is_string()) {
      return bad("a command is {\"cmd\": \"play\" | \"pause\" | \"seek\" | \"speed\", ...}");
    }
    const std::string c = cmd["cmd"].get<std::string>();
    if (c == "play") {
      if (t_ >= times_.back()) t_ = times_.front();
      playing_ = true;
      started_ = true;
    } else if (c == "pause") {
      playing_ = false;
      started_ = true;
    } else if (c == "seek") {
      if (!cmd.contains("t_s") || !cmd["t_s"].is_number() ||
          !std::isfinite(cmd["t_s"].get<double>())) {
        return bad("seek: t_s (a number of seconds) is missing");
      }
      t_ = std::clamp(cmd["t_s"].get<double>(), times_.front(), times_.back());
    } else if (c == "speed") {
      if (!cmd.contains("x") || !cmd["x"].is_number() ||
          !(cmd["x"].get<double>() >= 0.05 && cmd["x"].get<double>() <= 20.0)) {
        return bad("speed: x must be a number in [0.05, 20]");
      }
      speed_ = cmd["x"].get<double>();
    } else {
      return bad("unknown command '" + c + "' (play, pause, seek, speed)");
    }
    // The next poll sends the shown state again, with the new position, playing flag and speed,
    // even where the shown row is unchanged (a pause): the page learns at once that it took.
    shown_ = SIZE_MAX;
    force_ = true;
    return {};
  }

  [[nodiscard]] nlohmann::json status() const override {
    return {{"source", "replay"},
            {"replay", position()},
            {"rows", states_.size()},
            {"watchdog_rows", wd_times_.size()},
            {"pushed", pushed_}};
  }

 private:
  /// The watchdog trace's columns: numbers (checked), and the indices of the text columns.
  struct WatchdogColumns {
    std::vector<double> time_s;
    /// now, closing, predicted clearance, stop horizon, beep, estop, speed request, speed, seq.
    std::vector<std::vector<double>> n;
    int pair_c = -1, cause_c = -1, cpair_c = -1, mode_c = -1;
    /// Newer traces: what the viewer drew live (the pairs with their bands, and the path).
    bool drawn = false;
    /// pair now, predicted, d_low, d_high; closest now, predicted, d_low, d_high (drawn only).
    std::vector<std::vector<double>> v;
    int closest_c = -1, path_c = -1;
  };

  static Result<WatchdogColumns, Error<ViewerError>> watchdog_columns(const text::CsvTable& w,
                                                                      const std::string& f) {
    WatchdogColumns c;
    auto t = numbers(w, f, "time_s");
    if (!t) return t.error();
    c.time_s = std::move(*t);
    for (const char* name :
         {"now_clearance_mm", "closing_clearance_mm", "predicted_clearance_mm", "stop_horizon_s",
          "beep_level", "estop", "speed_request", "speed_pct", "seq"}) {
      auto a = numbers(w, f, name, true);
      if (!a) return a.error();
      c.n.push_back(std::move(*a));
    }
    c.pair_c = w.column({"worst_pair"});
    c.cause_c = w.column({"cause"});
    c.cpair_c = w.column({"cause_pair"});
    c.mode_c = w.column({"mode"});
    if (c.pair_c < 0 || c.cause_c < 0 || c.cpair_c < 0 || c.mode_c < 0) {
      return bad(f + ": no column 'worst_pair', 'cause', 'cause_pair' or 'mode'");
    }
    c.drawn = w.column({"path_tool_mm"}) >= 0;
    if (!c.drawn) return c;
    for (const char* name :
         {"pair_now_mm", "pair_predicted_mm", "pair_d_low_mm", "pair_d_high_mm", "closest_now_mm",
          "closest_predicted_mm", "closest_d_low_mm", "closest_d_high_mm"}) {
      auto a = numbers(w, f, name, true);
      if (!a) return a.error();
      c.v.push_back(std::move(*a));
    }
    c.closest_c = w.column({"closest_pair"});
    c.path_c = w.column({"path_tool_mm"});
    if (c.closest_c < 0) return bad(f + ": no column 'closest_pair'");
    return c;
  }

  /// Data row r of the watchdog trace as the diagnostics the live viewer would have received.
  static Result<wire::Diagnostics, Error<ViewerError>> watchdog_row(const text::CsvTable& w,
                                                                    const WatchdogColumns& c,
                                                                    const std::string& f,
                                                                    std::size_t r) {
    const auto& n = c.n;
    const auto& row = w.rows[r];
    wire::Diagnostics d;
    d.state_seq = static_cast<std::uint32_t>(std::max(0.0, std::isfinite(n[8][r]) ? n[8][r] : 0.0));
    d.mode =
        row[static_cast<std::size_t>(c.mode_c)] == "MANUAL" ? wire::Mode::Manual : wire::Mode::Auto;
    const std::string& cp = row[static_cast<std::size_t>(c.cpair_c)];
    const std::string& wp = row[static_cast<std::size_t>(c.pair_c)];
    const std::string& pair = cp.empty() ? wp : cp;
    if (c.drawn) {
      const auto& v = c.v;
      // The trace names pairs, not their index: 0 marks "present".
      if (!pair.empty() && std::isfinite(v[0][r]))
        set_pair(d.worst, pair, v[0][r], v[1][r], v[2][r], v[3][r]);
      const std::string& closest = row[static_cast<std::size_t>(c.closest_c)];
      if (!closest.empty()) set_pair(d.closest, closest, v[4][r], v[5][r], v[6][r], v[7][r]);
      auto path = path_points(row[static_cast<std::size_t>(c.path_c)], d);
      if (!path.empty())
        return bad(f + ": data row " + std::to_string(r + 1) + ", column 'path_tool_mm': " + path);
    } else if (!pair.empty() || std::isfinite(n[0][r])) {
      // Older traces name the pair only while one approaches; their clearances are of all pairs,
      // and they have neither the path nor the bands.
      set_pair(d.worst, pair.empty() ? "all pairs (none approaching)" : pair, n[0][r],
               std::isfinite(n[1][r]) ? n[1][r] : n[2][r], std::nan(""), std::nan(""));
    }
    d.horizon_s = n[3][r];
    d.beep_level =
        static_cast<std::uint8_t>(std::clamp(std::isfinite(n[4][r]) ? n[4][r] : 0.0, 0.0, 10.0));
    const bool estop = n[5][r] == 1.0, speed = n[6][r] == 1.0;
    d.set_speed = speed;
    d.speed_target_pct = std::isfinite(n[7][r]) ? n[7][r] : 100.0;
    d.decision = estop                                 ? wire::DiagDecision::EStop
                 : speed && d.speed_target_pct < 100.0 ? wire::DiagDecision::Slow
                 : d.beep_level > 0                    ? wire::DiagDecision::Beep
                                                       : wire::DiagDecision::None;
    d.cause = cause_code(row[static_cast<std::size_t>(c.cause_c)]);
    return d;
  }

  Status<Error<ViewerError>> load_watchdog(const std::filesystem::path& file) {
    if (!std::filesystem::exists(file)) return {};  // a run without the predictive watchdog
    const std::string f = file.string();
    auto wt = text::read_csv(file);
    if (!wt) return bad(wt.error().message);
    const text::CsvTable& w = *wt;
    if (w.rows.size() > kViewerMaxReplayRows)
      return bad(f + ": more than kViewerMaxReplayRows rows");
    auto cols = watchdog_columns(w, f);
    if (!cols) return cols.error();
    wd_times_ = cols->time_s;
    for (std::size_t r = 0; r < w.rows.size(); ++r) {
      if (r > 0 && wd_times_[r] < wd_times_[r - 1])
        return bad(f + ": data row " + std::to_string(r + 1) + ": time_s goes back");
      auto d = watchdog_row(w, *cols, f, r);
      if (!d) return d.error();
      diags_.push_back(*d);
    }
    return {};
  }

  static void set_pair(wire::DiagPair& p, const std::string& name, double now_mm,
                       double predicted_mm, double d_low_mm, double d_high_mm) {
    p.index = 0;
    std::snprintf(p.name.data(), p.name.size(), "%s", name.c_str());
    p.now_m = now_mm / 1e3;
    p.predicted_m = predicted_mm / 1e3;
    p.d_low_m = d_low_mm / 1e3;
    p.d_high_m = d_high_mm / 1e3;
  }

  /// "x y z;x y z;..." (mm) into d.path_tool_m (m); "" when fine, else what is wrong.
  static std::string path_points(const std::string& cell, wire::Diagnostics& d) {
    d.path_count = 0;
    if (cell.empty()) return "";
    std::size_t start = 0;
    while (start <= cell.size()) {
      const std::size_t end = std::min(cell.find(';', start), cell.size());
      if (d.path_count >= kMaxPathPoints)
        return "more than kMaxPathPoints = " + std::to_string(kMaxPathPoints) + " points";
      const std::string point = cell.substr(start, end - start);
      auto& out = d.path_tool_m[d.path_count];
      std::size_t coords = 0, at = 0;
      while ((at = point.find_first_not_of(' ', at)) != std::string::npos) {
        const std::size_t to = std::min(point.find(' ', at), point.size());
        const auto x = parse_double(std::string_view(point).substr(at, to - at), -1e5, 1e5);
        if (!x || coords == 3) break;
        out[coords++] = *x / 1e3;
        at = to;
      }
      if (coords != 3 || at != std::string::npos) {
        return "point " + std::to_string(d.path_count + 1) + " '" + point +
               "' is not three numbers x y z (mm)";
      }
      ++d.path_count;
      start = end + 1;
    }
    return "";
  }

  [[nodiscard]] std::size_t index_at(double t) const {
    const auto it = std::upper_bound(times_.begin(), times_.end(), t);
    return it == times_.begin() ? 0 : static_cast<std::size_t>(it - times_.begin()) - 1;
  }

  [[nodiscard]] nlohmann::json position() const {
    return {{"t_s", t_},
            {"start_s", times_.front()},
            {"end_s", times_.back()},
            {"playing", playing_},
            {"speed", speed_}};
  }

  nlohmann::json message(std::size_t i) {
    const wire::RobotState& s = states_[i];
    nlohmann::json j = {
        {"type", "sample"}, {"source", "replay"}, {"state", state_json(s)}, {"replay", position()}};
    j["state"]["time_s"] = times_[i];
    j["true_clearance_mm"] =
        i < true_mm_.size() ? mm_or_null(true_mm_[i] / 1e3) : nlohmann::json(nullptr);
    const auto it = std::upper_bound(wd_times_.begin(), wd_times_.end(), times_[i] + 1e-9);
    if (it != wd_times_.begin()) {
      const auto k = static_cast<std::size_t>(it - wd_times_.begin()) - 1;
      j["diag"] = diag_json(diags_[k]);
      j["diag_current"] = times_[i] - wd_times_[k] < 0.1;
    } else {
      j["diag"] = nullptr;
      j["diag_current"] = false;
    }
    j["witness"] = witness_.at(s.q_meas_rad);
    return j;
  }

  Witness witness_;
  std::vector<double> times_, true_mm_, wd_times_;
  std::vector<wire::RobotState> states_;
  std::vector<wire::Diagnostics> diags_;
  double t_ = 0.0, speed_ = 1.0;
  bool playing_ = false, force_ = true, started_ = false;
  std::size_t shown_ = SIZE_MAX;
  std::int64_t last_ns_ = 0, pushed_ns_ = 0;
  std::uint64_t pushed_ = 0;
  std::string latest_ = R"({"have_state":false})";
};

}  // namespace

Result<std::unique_ptr<Feed>, Error<ViewerError>> make_replay_feed(
    const std::filesystem::path& run_dir, const cell::CellModel& cell) {
  auto feed = std::make_unique<ReplayFeed>(cell);
  if (auto st = feed->load(run_dir); !st) return st.error();
  return std::unique_ptr<Feed>(std::move(feed));
}

std::filesystem::path run_cell_dir(const std::filesystem::path& run_dir) {
  std::ifstream in(run_dir / "controller.json");
  if (!in) return {};
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("cell_dir") || !j["cell_dir"].is_string())
    return {};
  return j["cell_dir"].get<std::string>();
}

}  // namespace vigil::viewer
