// CSV traces and the per-run SVG.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "vigil/scenario/plot.hpp"

namespace vs = vigil::scenario;

namespace {

// 2 s of a jog: clearance falls, beeps rise, e-stop latches at 1.5 s.
std::string trace() {
  std::string s = "# controller trace\ncycle,time_ns,mode,monitor_speed_cmd_pct,monitor_speed_eff_pct,beep_level,estop_latched,true_clearance_mm\n";
  for (int i = 0; i < 125; ++i) {
    const double t = i * 0.016;
    const bool estop = t >= 1.5;
    char row[160];
    std::snprintf(row, sizeof row, "%d,%lld,MANUAL,100,%s,%d,%d,%.3f\n", i, 1'000'000'000LL + i * 16'000'000LL,
                  estop ? "0" : "100", std::min(10, i / 10), estop ? 1 : 0, 200.0 - 120.0 * t);
    s += row;
  }
  return s;
}

}  // namespace

TEST(Csv, ParsesAndRejectsRaggedRows) {
  auto t = vs::parse_csv("a,b\n1,2\n3,x\n", "t.csv");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->column({"z", "b"}), 1);
  EXPECT_EQ(t->column({"z"}), -1);
  const auto b = t->numbers(1);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_DOUBLE_EQ(b[0], 2.0);
  EXPECT_TRUE(std::isnan(b[1]));
  auto bad = vs::parse_csv("a,b\n1,2\n3\n", "t.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("t.csv:3"), std::string::npos);
  EXPECT_FALSE(vs::parse_csv("", "e.csv").ok());
}

TEST(Plot, ExtractsSeriesFromTheControllerTrace) {
  auto t = vs::parse_csv(trace(), "trace.csv");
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
  auto t = vs::parse_csv("a,b\n1,2\n", "x.csv");
  ASSERT_TRUE(t.ok());
  auto d = vs::plot_data_from_traces(*t, nullptr);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("time"), std::string::npos);
}

TEST(Plot, SvgHasFourLabelledPanelsLegendAndEstopShading) {
  auto t = vs::parse_csv(trace(), "trace.csv");
  auto w = vs::parse_csv("t_s,predicted_clearance_mm\n0,150\n1,60\n1.5,5\n", "wd.csv");
  ASSERT_TRUE(t.ok() && w.ok());
  auto d = vs::plot_data_from_traces(*t, &*w);
  ASSERT_TRUE(d.ok());
  d->title = "jog <test>";
  d->events.emplace_back(1.0, "watchdog kill");
  const std::string svg = vs::render_svg(*d);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  for (const char* label : {"clearance [mm]", "monitor speed [%]", "beep level [0-10]", ">mode<", "time [s]",
                            "true (emulator)", "predicted (watchdog)", "effective", "e-stop latched", "MANUAL",
                            "AUTO", "watchdog kill", "jog &lt;test&gt;", ">contact<"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  EXPECT_EQ(svg.find("<test>"), std::string::npos);  // escaped
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
  // e-stop shading: a translucent red rectangle in each of the 4 panels.
  std::size_t shades = 0;
  for (std::size_t p = svg.find("fill=\"#e53935\" fill-opacity=\"0.12\""); p != std::string::npos;
       p = svg.find("fill=\"#e53935\" fill-opacity=\"0.12\"", p + 1))
    ++shades;
  EXPECT_EQ(shades, 4u);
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
