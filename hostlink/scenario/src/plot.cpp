// SVG plots of a scenario run (no plotting library: plain SVG text).
#include "vigil/scenario/plot.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "vigil/program/template.hpp"

namespace vigil::scenario {

using program::format_number;
using text::CsvTable;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::vector<double> time_column(const CsvTable& t, std::string& err) {
  int c = t.column({"t_s", "time_s", "t"});
  if (c >= 0) return t.numbers(c);
  c = t.column({"time_ns", "t_ns", "controller_time_ns", "state_time_ns"});
  if (c >= 0) {
    auto v = t.numbers(c);
    const double t0 = v.empty() ? 0.0 : v.front();
    (void)t0;
    for (auto& x : v) x *= 1e-9;
    return v;
  }
  c = t.column({"cycle"});
  if (c >= 0) {
    auto v = t.numbers(c);
    for (auto& x : v) x *= 0.016;
    return v;
  }
  err = "no time column (t_s, time_s, time_ns or cycle)";
  return {};
}

std::vector<double> mode_values(const CsvTable& t) {
  const int c = t.column({"mode", "mode_name"});
  std::vector<double> v;
  if (c < 0) return std::vector<double>(t.rows.size(), kNaN);
  for (const auto& s : t.texts(c)) {
    const std::string l = lower(s);
    if (l == "auto" || l == "1")
      v.push_back(1.0);
    else if (l == "manual" || l == "0")
      v.push_back(0.0);
    else
      v.push_back(kNaN);
  }
  return v;
}

std::vector<double> flag_values(const CsvTable& t, std::initializer_list<const char*> names) {
  const int c = t.column(names);
  std::vector<double> v;
  if (c < 0) return std::vector<double>(t.rows.size(), 0.0);
  for (const auto& s : t.texts(c)) {
    const std::string l = lower(s);
    v.push_back(l == "1" || l == "true" || l == "yes" ? 1.0 : 0.0);
  }
  return v;
}

std::vector<double> numeric_or_nan(const CsvTable& t, std::initializer_list<const char*> names) {
  const int c = t.column(names);
  if (c < 0) return std::vector<double>(t.rows.size(), kNaN);
  return t.numbers(c);
}

struct Range {
  double lo = 0.0, hi = 1.0;
};

Range finite_range(std::initializer_list<const std::vector<double>*> series) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto* s : series)
    for (double x : *s)
      if (std::isfinite(x)) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
  if (!(lo <= hi)) return {0.0, 1.0};
  if (hi - lo < 1e-9) {
    lo -= 1.0;
    hi += 1.0;
  }
  return {lo, hi};
}

double nice_step(double span, int ticks) {
  const double raw = span / std::max(1, ticks);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (raw <= m * mag) return m * mag;
  return 10.0 * mag;
}

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

std::string f1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

/// Colour and legend text of a stop band by the controller's stop reason.
std::pair<const char*, std::string> stop_style(const std::string& reason) {
  if (reason == "estop_host") return {"#e53935", "watchdog e-stop"};
  if (reason == "native_obstacle") return {"#8e24aa", "controller stop: native_obstacle"};
  if (reason == "heartbeat_lost") return {"#fb8c00", "controller stop: heartbeat lost"};
  if (reason == "estop_pendant") return {"#3949ab", "pendant e-stop"};
  return {"#757575", "controller stop: " + reason};
}

bool is_stop(const std::string& r) { return !r.empty() && r != "none"; }

struct HLine {
  double v;
  std::string label, color;
};

struct Line {
  const std::vector<double>* t;
  const std::vector<double>* v;
  std::string label, color;
  bool dashed = false;
  bool step = false;
};

class Svg {
 public:
  static constexpr double kWidth = 1040, kLeft = 78, kRight = 260, kPanelH = 150, kGap = 42,
                          kTop = 76;

  Svg(double t0, double t1, std::size_t panels) : t0_(t0), t1_(t1 > t0 ? t1 : t0 + 1.0) {
    height_ = kTop + static_cast<double>(panels) * (kPanelH + kGap) + 20;
  }

  double x(double t) const { return kLeft + (t - t0_) / (t1_ - t0_) * (kWidth - kLeft - kRight); }

  void header(const std::string& title, const std::string& subtitle) {
    std::size_t cut = subtitle.size();
    if (subtitle.size() > 120) {
      cut = subtitle.find("; constant:");
      if (cut == std::string::npos || cut > 140) cut = subtitle.rfind(", ", 120);
      if (cut == std::string::npos) cut = subtitle.size();
    }
    o_ << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\""
       << height_ << "\" viewBox=\"0 0 " << kWidth << ' ' << height_
       << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
       << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
       << "<text x=\"" << kLeft << "\" y=\"24\" font-size=\"16\" font-weight=\"bold\">"
       << esc(title) << "</text>\n"
       << "<text x=\"" << kLeft << "\" y=\"42\" fill=\"#444\">" << esc(subtitle.substr(0, cut))
       << "</text>\n";
    // A long subtitle goes on two lines, split before "; constant:" (or at a comma).
    if (cut < subtitle.size())
      o_ << "<text x=\"" << kLeft << "\" y=\"58\" fill=\"#444\">" << esc(subtitle.substr(cut + 2))
         << "</text>\n";
  }

  // Draws one panel; returns its top y.
  void panel(std::size_t index, const std::string& ylabel, Range r, const std::vector<Line>& lines,
             const std::vector<HLine>& hlines, const std::vector<std::string>* ytick_names,
             const std::vector<double>& estop_t, const std::vector<std::string>& stops,
             const std::vector<std::pair<double, std::string>>& events, bool xlabels) {
    const double top = kTop + static_cast<double>(index) * (kPanelH + kGap);
    const double bottom = top + kPanelH;
    const double left = kLeft, right = kWidth - kRight;
    const auto y = [&](double v) { return bottom - (v - r.lo) / (r.hi - r.lo) * kPanelH; };
    o_ << "<g>\n<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << right - left
       << "\" height=\"" << kPanelH << "\" fill=\"#fafafa\" stroke=\"#888\"/>\n";
    // stop bands, by reason
    std::vector<std::string> reasons_seen;
    for (std::size_t i = 0; i < stops.size() && i < estop_t.size();) {
      if (!is_stop(stops[i])) {
        ++i;
        continue;
      }
      std::size_t k = i;
      while (k + 1 < stops.size() && k + 1 < estop_t.size() && stops[k + 1] == stops[i]) ++k;
      const double xa = x(estop_t[i]), xb = x(k + 1 < estop_t.size() ? estop_t[k + 1] : estop_t[k]);
      o_ << "<rect x=\"" << f1(xa) << "\" y=\"" << top << "\" width=\""
         << f1(std::max(1.0, xb - xa)) << "\" height=\"" << kPanelH << "\" fill=\""
         << stop_style(stops[i]).first << "\" fill-opacity=\"0.12\"/>\n";
      if (std::find(reasons_seen.begin(), reasons_seen.end(), stops[i]) == reasons_seen.end())
        reasons_seen.push_back(stops[i]);
      i = k + 1;
    }
    // y ticks
    if (ytick_names != nullptr) {
      for (std::size_t k = 0; k < ytick_names->size(); ++k) {
        const double yy = y(static_cast<double>(k));
        o_ << "<line x1=\"" << left << "\" x2=\"" << right << "\" y1=\"" << f1(yy) << "\" y2=\""
           << f1(yy) << "\" stroke=\"#ddd\"/><text x=\"" << left - 6 << "\" y=\"" << f1(yy + 4)
           << "\" text-anchor=\"end\">" << esc((*ytick_names)[k]) << "</text>\n";
      }
    } else {
      const double step = nice_step(r.hi - r.lo, 5);
      for (double v = std::ceil(r.lo / step) * step; v <= r.hi + 1e-9; v += step) {
        const double yy = y(v);
        o_ << "<line x1=\"" << left << "\" x2=\"" << right << "\" y1=\"" << f1(yy) << "\" y2=\""
           << f1(yy) << "\" stroke=\"#ddd\"/><text x=\"" << left - 6 << "\" y=\"" << f1(yy + 4)
           << "\" text-anchor=\"end\">" << format_number(std::round(v * 1000.0) / 1000.0)
           << "</text>\n";
      }
    }
    // x ticks
    const double xs = nice_step(t1_ - t0_, 10);
    for (double t = std::ceil(t0_ / xs) * xs; t <= t1_ + 1e-9; t += xs) {
      const double xx = x(t);
      o_ << "<line x1=\"" << f1(xx) << "\" x2=\"" << f1(xx) << "\" y1=\"" << top << "\" y2=\""
         << bottom << "\" stroke=\"#eee\"/><text x=\"" << f1(xx) << "\" y=\"" << bottom + 14
         << "\" text-anchor=\"middle\">" << format_number(std::round(t * 100.0) / 100.0)
         << "</text>\n";
    }
    if (xlabels)
      o_ << "<text x=\"" << (left + right) / 2 << "\" y=\"" << bottom + 32
         << "\" text-anchor=\"middle\">time [s]</text>\n";
    o_ << "<text transform=\"translate(" << 18 << ',' << (top + bottom) / 2
       << ") rotate(-90)\" text-anchor=\"middle\">" << esc(ylabel) << "</text>\n";
    // reference lines
    for (const auto& h : hlines) {
      if (h.v < r.lo || h.v > r.hi) continue;
      o_ << "<line x1=\"" << left << "\" x2=\"" << right << "\" y1=\"" << f1(y(h.v)) << "\" y2=\""
         << f1(y(h.v)) << "\" stroke=\"" << h.color
         << "\" stroke-width=\"1.2\" stroke-dasharray=\"2,3\"/><text x=\"" << right - 4 << "\" y=\""
         << f1(y(h.v) - 3) << "\" text-anchor=\"end\" fill=\"" << h.color << "\" font-size=\"10\">"
         << esc(h.label) << "</text>\n";
    }
    // events
    for (const auto& [t, label] : events) {
      if (t < t0_ || t > t1_) continue;
      o_ << "<line x1=\"" << f1(x(t)) << "\" x2=\"" << f1(x(t)) << "\" y1=\"" << top << "\" y2=\""
         << bottom << "\" stroke=\"#6a1b9a\" stroke-dasharray=\"5,3\"/>";
      if (index == 0)
        o_ << "<text x=\"" << f1(x(t) + 3) << "\" y=\"" << top + 12
           << "\" fill=\"#6a1b9a\" font-size=\"10\">" << esc(label) << "</text>";
      o_ << '\n';
    }
    // series (clipped to the panel)
    o_ << "<clipPath id=\"clip" << index << "\"><rect x=\"" << left << "\" y=\"" << top - 1
       << "\" width=\"" << right - left << "\" height=\"" << kPanelH + 2
       << "\"/></clipPath>\n<g clip-path=\"url(#clip" << index << ")\">\n";
    for (const auto& l : lines) {
      std::string d;
      bool pen = false;
      double prev_y = 0.0;
      const std::size_t n = std::min(l.t->size(), l.v->size());
      for (std::size_t i = 0; i < n; ++i) {
        const double v = (*l.v)[i], t = (*l.t)[i];
        if (!std::isfinite(v) || !std::isfinite(t)) {
          pen = false;
          continue;
        }
        const double vv = std::clamp(v, r.lo - (r.hi - r.lo), r.hi + (r.hi - r.lo));
        if (pen && l.step) d += "L" + f1(x(t)) + "," + f1(prev_y);
        d += (pen ? "L" : "M") + f1(x(t)) + "," + f1(y(vv));
        prev_y = y(vv);
        pen = true;
      }
      if (d.empty()) continue;
      o_ << "<path d=\"" << d << "\" fill=\"none\" stroke=\"" << l.color
         << "\" stroke-width=\"1.6\"" << (l.dashed ? " stroke-dasharray=\"6,3\"" : "") << "/>\n";
    }
    o_ << "</g>\n";
    // legend
    double ly = top + 14;
    for (const auto& l : lines) {
      o_ << "<line x1=\"" << right + 10 << "\" x2=\"" << right + 34 << "\" y1=\"" << ly - 4
         << "\" y2=\"" << ly - 4 << "\" stroke=\"" << l.color << "\" stroke-width=\"2\""
         << (l.dashed ? " stroke-dasharray=\"6,3\"" : "") << "/>";
      // A pair name is long: one line per body ("a <->", then "b").
      const std::size_t cut = l.label.find(" <-> ");
      if (cut == std::string::npos) {
        o_ << "<text x=\"" << right + 40 << "\" y=\"" << ly << "\">" << esc(l.label) << "</text>\n";
      } else {
        o_ << "<text x=\"" << right + 40 << "\" y=\"" << ly << "\">"
           << esc(l.label.substr(0, cut + 4)) << "</text><text x=\"" << right + 52 << "\" y=\""
           << ly + 14 << "\">" << esc(l.label.substr(cut + 5)) << "</text>\n";
        ly += 14;
      }
      ly += 18;
    }
    for (const auto& r : reasons_seen) {
      o_ << "<rect x=\"" << right + 10 << "\" y=\"" << ly - 10
         << "\" width=\"24\" height=\"10\" fill=\"" << stop_style(r).first
         << "\" fill-opacity=\"0.3\"/><text x=\"" << right + 40 << "\" y=\"" << ly << "\">"
         << esc(stop_style(r).second) << "</text>\n";
      ly += 18;
    }
    o_ << "</g>\n";
  }

  std::string finish() {
    o_ << "</svg>\n";
    return o_.str();
  }

 private:
  double t0_, t1_, height_ = 0.0;
  std::ostringstream o_;
};

}  // namespace

Result<PlotData, ScenarioErr> plot_data_from_traces(const CsvTable& controller,
                                                    const CsvTable* watchdog) {
  PlotData d;
  std::string err;
  d.t_s = time_column(controller, err);
  if (!err.empty()) return ScenarioErr{ScenarioError::Parse, "controller trace: " + err};
  if (!d.t_s.empty()) {
    const double t0 = d.t_s.front();
    if (controller.column({"t_s", "time_s", "t"}) < 0)
      for (auto& t : d.t_s) t -= t0;
  }
  d.true_clearance_mm = numeric_or_nan(controller, {"true_clearance_mm", "clearance_mm"});
  d.monitor_cmd_pct = numeric_or_nan(controller, {"monitor_speed_cmd_pct", "monitor_cmd_pct"});
  d.monitor_eff_pct =
      numeric_or_nan(controller, {"monitor_speed_eff_pct", "monitor_eff_pct", "monitor_speed_pct"});
  d.beep_level = numeric_or_nan(controller, {"beep_level", "beep"});
  d.mode = mode_values(controller);
  d.estop = flag_values(controller, {"estop_latched", "estop"});
  if (const int sc = controller.column({"stop_reason"}); sc >= 0) {
    d.stop_reason = controller.texts(sc);
  } else {
    // No reason column: a latched e-stop of unknown origin.
    for (double e : d.estop) d.stop_reason.push_back(e > 0.5 ? "unknown" : "none");
  }
  if (watchdog != nullptr) {
    std::string werr;
    d.pred_t_s = time_column(*watchdog, werr);
    if (!werr.empty()) return ScenarioErr{ScenarioError::Parse, "watchdog trace: " + werr};
    // The closing pair's predicted clearance (what the decision acts on), else the minimum.
    d.predicted_clearance_mm =
        numeric_or_nan(*watchdog, {"closing_clearance_mm", "predicted_clearance_mm",
                                   "min_predicted_clearance_mm", "pred_clearance_mm"});
  }
  return d;
}

namespace {

/// True when the series takes more than one finite value (a panel that says something).
bool varies(const std::vector<double>& v) {
  double first = kNaN;
  for (double x : v) {
    if (!std::isfinite(x)) continue;
    if (!std::isfinite(first))
      first = x;
    else if (std::abs(x - first) > 1e-9)
      return true;
  }
  return false;
}

}  // namespace

std::string render_svg(const PlotData& d) {
  double t0 = 0.0, t1 = 1.0;
  if (!d.t_s.empty()) {
    const Range r = finite_range({&d.t_s});
    t0 = std::min(0.0, r.lo);
    t1 = r.hi;
  }
  // Panels that say nothing (constant over the whole run) are left out.
  const bool speed_panel = varies(d.monitor_cmd_pct) || varies(d.monitor_eff_pct) ||
                           std::any_of(d.monitor_eff_pct.begin(), d.monitor_eff_pct.end(),
                                       [](double v) { return v < 99.95; });
  const bool beep_panel =
      varies(d.beep_level) ||
      std::any_of(d.beep_level.begin(), d.beep_level.end(), [](double v) { return v > 0.0; });
  const bool mode_panel = varies(d.mode);
  const std::size_t panels =
      1 + (speed_panel ? 1 : 0) + (beep_panel ? 1 : 0) + (mode_panel ? 1 : 0);
  Svg svg(t0, t1, panels);
  std::string subtitle = d.subtitle;
  std::vector<std::string> dropped;
  if (!speed_panel) dropped.push_back("monitor speed 100 %");
  if (!beep_panel) dropped.push_back("beep level 0");
  if (!mode_panel && !d.mode.empty() && std::isfinite(d.mode.front()))
    dropped.push_back(std::string("mode ") + (d.mode.front() > 0.5 ? "AUTO" : "MANUAL"));
  if (!dropped.empty()) {
    subtitle += "; constant:";
    for (std::size_t i = 0; i < dropped.size(); ++i) subtitle += (i ? ", " : " ") + dropped[i];
  }
  svg.header(d.title, subtitle);
  std::size_t index = 0;
  const auto last = [&] { return index + 1 == panels; };

  // Clearance: the pairs closest to their thresholds (true, per pair), with the first pair's
  // d_low and d_high; else the minimum over all pairs. The interesting band: contact to 300 mm.
  static const char* kPairColors[] = {"#1565c0", "#00897b", "#9e9d24"};
  std::vector<Line> cl;
  std::vector<HLine> hl{{0.0, "contact", "#424242"}};
  Range cr{0.0, 50.0};
  if (!d.pairs.empty()) {
    std::vector<const std::vector<double>*> series;
    for (std::size_t i = 0; i < d.pairs.size() && i < 3; ++i) {
      cl.push_back({&d.t_s, &d.pairs[i].clearance_mm, "true " + d.pairs[i].name, kPairColors[i],
                    false, false});
      series.push_back(&d.pairs[i].clearance_mm);
    }
    const PairSeries& p0 = d.pairs.front();
    hl.push_back({p0.d_low_mm, "d_low " + f1(p0.d_low_mm) + " mm", "#c62828"});
    hl.push_back({p0.d_high_mm, "d_high " + f1(p0.d_high_mm) + " mm", "#ef6c00"});
    double lo = 0.0, hi = p0.d_high_mm * 1.5;
    for (const auto* v : series)
      for (double x : *v)
        if (std::isfinite(x)) lo = std::min(lo, x);
    // Show the first pair's whole range up to 300 mm.
    for (double x : p0.clearance_mm)
      if (std::isfinite(x)) hi = std::max(hi, std::min(x, 300.0));
    cr = {lo - 5.0, std::max(hi, 50.0)};
  } else {
    cr = finite_range({&d.true_clearance_mm, &d.predicted_clearance_mm});
    cr.lo = std::min(0.0, cr.lo) - 5.0;
    cr.hi = std::clamp(cr.hi, 50.0, 300.0);
    cl.push_back(
        {&d.t_s, &d.true_clearance_mm, "true, all pairs (emulator)", "#1565c0", false, false});
  }
  if (!d.predicted_clearance_mm.empty() &&
      std::any_of(d.predicted_clearance_mm.begin(), d.predicted_clearance_mm.end(),
                  [](double v) { return std::isfinite(v); }))
    cl.push_back({&d.pred_t_s, &d.predicted_clearance_mm, "predicted, closing pair", "#ef6c00",
                  true, false});
  svg.panel(index, "clearance [mm]", cr, cl, hl, nullptr, d.t_s, d.stop_reason, d.events, last());
  ++index;

  if (speed_panel) {
    std::vector<Line> ml{{&d.t_s, &d.monitor_cmd_pct, "commanded", "#9e9e9e", true, true},
                         {&d.t_s, &d.monitor_eff_pct, "effective", "#2e7d32", false, false}};
    svg.panel(index, "monitor speed [%]", {0.0, 105.0}, ml, {}, nullptr, d.t_s, d.stop_reason,
              d.events, last());
    ++index;
  }
  if (beep_panel) {
    std::vector<Line> bl{{&d.t_s, &d.beep_level, "beep level", "#6d4c41", false, true}};
    svg.panel(index, "beep level [0-10]", {0.0, 10.5}, bl, {}, nullptr, d.t_s, d.stop_reason,
              d.events, last());
    ++index;
  }
  if (mode_panel) {
    static const std::vector<std::string> modes{"MANUAL", "AUTO"};
    std::vector<Line> mo{{&d.t_s, &d.mode, "mode", "#37474f", false, true}};
    svg.panel(index, "mode", {-0.3, 1.3}, mo, {}, &modes, d.t_s, d.stop_reason, d.events, last());
  }
  return svg.finish();
}

Status<ScenarioErr> write_text_file(const std::filesystem::path& file, const std::string& text) {
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) return ScenarioErr{ScenarioError::Io, file.string() + ": cannot write"};
  out << text;
  out.close();
  if (!out) return ScenarioErr{ScenarioError::Io, file.string() + ": write failed"};
  return {};
}

}  // namespace vigil::scenario
