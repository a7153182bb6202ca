# Ground truth of the emulator (unit) and an end-to-end subset of the scenario battery
# (label scenario: real processes, real DDS on loopback; the full battery is ./vigil scenarios).
vigil_add_test(NAME test_ground_truth LABEL unit
  SOURCES test_ground_truth.cpp
  LIBS vigil::sim vigil::geometry vigil::cell vigil::alloc_hook)

vigil_add_test(NAME test_scenario_battery LABEL scenario TIMEOUT 400
  SOURCES test_battery_subset.cpp
  LIBS vigil::scenario)
add_dependencies(test_scenario_battery vigil-controller vigil-scenario vigil-watchdog)
