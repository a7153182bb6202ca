// One reader of the controller's sections: vigil-controller and vigil-check program
// (params::load_controller_params), vigil-watchdog / vigil-check
// (watchdog::load_watchdog_params) and vigil-plan (planner::load_planner_config) accept and refuse
// the same files with the same message.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "vigil/cell/cell_model.hpp"
#include "vigil/params/controller_params.hpp"
#include "vigil/params/controller_sections.hpp"
#include "vigil/planner/planner_config.hpp"
#include "vigil/watchdog/watchdog_params.hpp"

namespace vigil {
namespace {

const cell::CellModel& ref() {
  static const cell::CellModel c = std::move(cell::load_cell(cell::reference_cell_dir())).value();
  return c;
}

struct Outcome {
  bool ok;
  std::string message;
};

Outcome controller(const std::string& yaml) {
  auto r = params::load_controller_params_text(yaml, "p.yaml", ref());
  return {r.ok(), r.ok() ? "" : r.error().message};
}
Outcome watchdog_side(const std::string& yaml) {
  auto r = watchdog::load_watchdog_params_text(yaml, "p.yaml", ref());
  return {r.ok(), r.ok() ? "" : r.error().message};
}
Outcome planner_side(const std::string& yaml) {
  planner::PlannerConfig cfg;
  auto r = planner::load_planner_config_text(yaml, "p.yaml", ref(), cfg);
  return {r.ok(), r.ok() ? "" : r.error().message};
}

TEST(ControllerSections, SameVerdictAndMessageEverywhere) {
  const std::vector<std::string> files = {
      "controller:\n  cycle_ms: 16\n",
      "controller:\n  cylce_ms: 16\n",  // typo: unknown key
      "controller:\n  cycle_ms: 0\n",   // out of range
      "controller:\n  joint_speed_max_deg_s: [1000, 300, 375, 375, 375, 600, 90]\n",  // above the
                                                                                      // URDF
      "controller:\n  initial_joints_deg: [0, 0, 0, 0, 0, 0, 9999]\n",
      "controller:\n  servo_bandwidth_hz: 0.05\n",
      "heartbeat:\n  late_ms: 10\n",
      "heartbeat:\n  period_ms: 5000\n  late_ms: 6000\n  lost_ms: 7000\n",
      "noise:\n  frequency_hz: 40\n",
      "native_obstacles:\n  - {name: b, kind: box, center_mm: [0, 0, 0]}\n",
      "native_obstacles:\n  - {name: b, kind: blob, center_mm: [0, 0, 0], size_mm: [1, 1, 1]}\n",
      "link:\n  publish_every_cycles: 500\n",
      "link:\n  publish_every_cycles: 100\n",
      "link:\n  bogus: 1\n",
  };
  for (const auto& f : files) {
    const Outcome c = controller(f), w = watchdog_side(f), p = planner_side(f);
    EXPECT_EQ(c.ok, w.ok) << f << "controller: " << c.message << "\nwatchdog: " << w.message;
    EXPECT_EQ(c.message, w.message) << f;
    EXPECT_EQ(c.ok, p.ok) << f << "controller: " << c.message << "\nvigil-plan: " << p.message;
    EXPECT_EQ(c.message, p.message) << f;
  }
}

TEST(ControllerSections, RangesAgreeWithTheConsumers) {
  // publish_every_cycles: the DDS link accepts 1..100; the reader says so with file:line.
  const Outcome c = controller("link:\n  publish_every_cycles: 500\n");
  ASSERT_FALSE(c.ok);
  EXPECT_NE(c.message.find("p.yaml:2:3: link.publish_every_cycles: 500 is outside [1, 100] cycles"),
            std::string::npos)
      << c.message;
  // heartbeat.period_ms: the watchdog's link accepts 1..1000 ms.
  const Outcome h = controller("heartbeat:\n  period_ms: 5000\n  late_ms: 6000\n  lost_ms: 7000\n");
  ASSERT_FALSE(h.ok);
  EXPECT_NE(h.message.find("heartbeat.period_ms"), std::string::npos) << h.message;
}

TEST(ControllerSections, ReferenceFileReadsTheSameLimits) {
  const auto file = cell::reference_cell_dir() / "params.yaml";
  auto s = params::load_controller_params(file, ref());
  auto w = watchdog::load_watchdog_params(file, ref());
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_TRUE(w.ok()) << w.error().message;
  EXPECT_EQ(s->controller.native_obstacles.size(), 3u);
  EXPECT_EQ(s->controller.cycle_ns, w->controller.cycle_ns);
  for (std::size_t j = 0; j < s->controller.dof; ++j) {
    EXPECT_DOUBLE_EQ(s->controller.qd_max_rad_s[j], w->controller.motion.qd_max_rad_s[j]);
    EXPECT_DOUBLE_EQ(s->controller.qdd_max_rad_s2[j], w->controller.motion.qdd_max_rad_s2[j]);
  }
  EXPECT_DOUBLE_EQ(s->controller.linear_speed_max_m_s, w->controller.motion.linear_speed_max_m_s);
  EXPECT_DOUBLE_EQ(s->controller.heartbeat.ramp_down_per_s, w->controller.hb_ramp_down_per_s);
}

}  // namespace
}  // namespace vigil
