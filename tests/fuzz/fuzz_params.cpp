// Fuzz target: a whole params.yaml through every section reader (controller, heartbeat,
// noise, native_obstacles, link, watchdog, planner), as each executable reads it.
#include <cstdint>

#include "fuzz_support.hpp"
#include "vigil/params/controller_params.hpp"
#include "vigil/planner/planner_config.hpp"
#include "vigil/watchdog/watchdog_params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vigil;
  const std::string yaml = fuzz::text(data, size);
  const cell::CellModel& cell = fuzz::reference_cell();
  auto ctl = params::load_controller_params_text(yaml, "fuzz.yaml", cell);
  auto wd = watchdog::load_watchdog_params_text(yaml, "fuzz.yaml", cell);
  if (ctl && ctl->controller.native_obstacles.size() != ctl->obstacle_names.size()) {
    fuzz::property_failed("every native obstacle read has its name");
  }
  // vigil-plan: planner: and the controller's sections through the shared reader.
  planner::PlannerConfig cfg;
  (void)planner::load_planner_config_text(yaml, "fuzz.yaml", cell, cfg);
  return 0;
}
