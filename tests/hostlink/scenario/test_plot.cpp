// CSV traces and the per-run SVG.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "vigil/scenario/plot.hpp"

namespace vs = vigil::scenario;

namespace {

// 2 s of a jog: clearance falls, beeps rise, e-stop latches at 1.5 s (reason `reason`).
std::string trace(const char* reason = "estop_host") {
  std::string s =
      "# controller "
      "trace\ncycle,time_ns,mode,monitor_speed_cmd_pct,monitor_speed_eff_pct,beep_level,estop_"
      "latched,"
      "stop_reason,true_clearance_mm\n";
  for (int i = 0; i < 125; ++i) {
    const double t = i * 0.016;
    const bool estop = t >= 1.5;
    char row[200];
    std::snprintf(row, sizeof row, "%d,%lld,MANUAL,100,%s,%d,%d,%s,%.3f\n", i,
                  1'000'000'000LL + i * 16'000'000LL, estop ? "0" : "100", std::min(10, i / 10),
                  estop ? 1 : 0, estop ? reason : "none", 200.0 - 120.0 * t);
    s += row;
  }
  return s;
}

std::size_t count(const std::string& hay, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t p = hay.find(needle); p != std::string::npos; p = hay.find(needle, p + 1)) ++n;
  return n;
}

}  // namespace

TEST(Plot, ExtractsSeriesFromTheControllerTrace) {
  auto t = vigil::text::parse_csv(trace(), "trace.csv");
  ASSERT_TRUE(t.ok()) << t.error().message;
  auto d = vs::plot_data_from_traces(*t, nullptr);
  ASSERT_TRUE(d.ok()) << d.error().message;
  ASSERT_EQ(d->t_s.size(), 125u);
  EXPECT_DOUBLE_EQ(d->t_s.front(), 0.0);  // nanosecond clock re-based to the first cycle
  EXPECT_NEAR(d->t_s.back(), 124 * 0.016, 1e-9);
  EXPECT_NEAR(d->true_clearance_mm.front(), 200.0, 1e-6);
  EXPECT_DOUBLE_EQ(d->mode.front(), 0.0);
  EXPECT_DOUBLE_EQ(d->estop.back(), 1.0);
  EXPECT_DOUBLE_EQ(d->estop.front(), 0.0);
  EXPECT_DOUBLE_EQ(d->beep_level.back(), 10.0);
}

TEST(Plot, TraceWithoutTimeIsAnError) {
  auto t = vigil::text::parse_csv("a,b\n1,2\n", "x.csv");
  ASSERT_TRUE(t.ok());
  auto d = vs::plot_data_from_traces(*t, nullptr);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("time"), std::string::npos);
}

TEST(Plot, SvgHasLabelledPanelsLegendAndStopShadingByReason) {
  auto t = vigil::text::parse_csv(trace(), "trace.csv");
  auto w = vigil::text::parse_csv("t_s,predicted_clearance_mm\n0,150\n1,60\n1.5,5\n", "wd.csv");
  ASSERT_TRUE(t.ok() && w.ok());
  auto d = vs::plot_data_from_traces(*t, &*w);
  ASSERT_TRUE(d.ok());
  d->title = "jog <test>";
  d->events.emplace_back(1.0, "watchdog kill");
  const std::string svg = vs::render_svg(*d);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  for (const char* label :
       {"clearance [mm]", "monitor speed [%]", "beep level [0-10]", "time [s]",
        "true, all pairs (emulator)", "predicted, closing pair", "effective", "watchdog e-stop",
        "watchdog kill", "jog &lt;test&gt;", ">contact<", "constant: mode MANUAL"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  EXPECT_EQ(svg.find(">mode<"), std::string::npos) << "a constant mode says nothing: no panel";
  EXPECT_EQ(svg.find("<test>"), std::string::npos);  // escaped
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
  // The watchdog's e-stop (estop_host): a translucent red band in each of the 3 panels.
  EXPECT_EQ(count(svg, "fill=\"#e53935\" fill-opacity=\"0.12\""), 3u);
}

TEST(Plot, TheControllersOwnStopIsNotTheWatchdogsEstop) {
  auto t = vigil::text::parse_csv(trace("native_obstacle"), "trace.csv");
  ASSERT_TRUE(t.ok());
  auto d = vs::plot_data_from_traces(*t, nullptr);
  ASSERT_TRUE(d.ok());
  const std::string svg = vs::render_svg(*d);
  EXPECT_NE(svg.find("controller stop: native_obstacle"), std::string::npos);
  EXPECT_EQ(svg.find("watchdog e-stop"), std::string::npos);
  EXPECT_EQ(count(svg, "fill=\"#e53935\" fill-opacity=\"0.12\""), 0u);
  EXPECT_EQ(count(svg, "fill=\"#8e24aa\" fill-opacity=\"0.12\""), 3u);
}

TEST(Plot, PairSeriesDrawTheirThresholds) {
  vs::PlotData d;
  d.t_s = {0, 1, 2, 3};
  d.true_clearance_mm = {10, 9, 8, 7};  // a self pair, close by design
  d.pairs.push_back({"link7/probe <-> table/top", 20.0, 50.0, {120, 80, 40, 25}, 0.16});
  d.pairs.push_back({"link2/upper_arm <-> link4/forearm", 3.0, 10.0, {10, 9, 8, 7}, 0.57});
  d.monitor_cmd_pct = d.monitor_eff_pct = {100, 100, 100, 100};
  d.beep_level = {0, 0, 0, 0};
  d.mode = {1, 1, 1, 1};
  d.stop_reason = {"none", "none", "none", "none"};
  const std::string svg = vs::render_svg(d);
  for (const char* label :
       {"true link7/probe &lt;-&gt;</text>", ">table/top</text>", "true link2/upper_arm &lt;-&gt;",
        ">link4/forearm</text>", "d_low 20.0 mm", "d_high 50.0 mm",
        "constant: monitor speed 100 %, beep level 0, mode AUTO"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  EXPECT_EQ(svg.find("all pairs"), std::string::npos);
  EXPECT_EQ(svg.find("monitor speed [%]"), std::string::npos);
  EXPECT_EQ(svg.find("time [s]") != std::string::npos, true)
      << "the only panel carries the time axis";
}

TEST(Plot, PairSeriesFromTheReferenceCellPickTheClosestRelativeToThresholds) {
  // The arm at its home pose, then the elbow (J3) folding: the trace's joints in degrees.
  std::string csv = "cycle,time_s,q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg,q7_deg\n";
  for (int i = 0; i < 20; ++i) {
    char row[160];
    std::snprintf(row, sizeof row, "%d,%.3f,0,-30,%.1f,0,60,0,0\n", i, i * 0.016, 90.0 + 2.0 * i);
    csv += row;
  }
  auto t = vigil::text::parse_csv(csv, "trace.csv");
  ASSERT_TRUE(t.ok()) << t.error().message;
  vs::PlotData d;
  d.t_s = std::vector<double>(20, 0.0);
  auto st = vs::add_pair_series(*t, {}, {}, 2, d);
  ASSERT_TRUE(st.ok()) << st.error().message;
  ASSERT_EQ(d.pairs.size(), 2u);
  EXPECT_LE(d.pairs[0].worst, d.pairs[1].worst);
  for (const auto& p : d.pairs) {
    EXPECT_EQ(p.clearance_mm.size(), 20u);
    EXPECT_GT(p.d_high_mm, p.d_low_mm) << p.name;
    EXPECT_NE(p.name.find("<->"), std::string::npos);
  }
  // A trace without the joint columns cannot give pairs: an error naming the column.
  auto bad = vigil::text::parse_csv("cycle,time_s\n0,0\n", "trace.csv");
  ASSERT_TRUE(bad.ok());
  auto e = vs::add_pair_series(*bad, {}, {}, 2, d);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("q1_deg"), std::string::npos);
}

TEST(Plot, EmptyAndGappySeriesStillRender) {
  vs::PlotData d;
  d.title = "empty";
  const std::string svg = vs::render_svg(d);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  vs::PlotData g;
  g.t_s = {0, 1, 2, 3};
  g.true_clearance_mm = {10, NAN, 5, 3};
  g.monitor_cmd_pct = g.monitor_eff_pct = {100, 100, 50, 0};
  g.beep_level = {0, 0, 5, 10};
  g.mode = {1, 1, 1, 1};
  g.estop = {0, 0, 0, 0};
  const std::string s2 = vs::render_svg(g);
  EXPECT_EQ(s2.find("nan"), std::string::npos);
  EXPECT_NE(s2.find("<path d=\"M"), std::string::npos);
}
